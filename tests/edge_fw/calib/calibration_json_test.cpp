#include "edgegrasp/edge_fw/calib/calibration_json.hpp"

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "calib_fixtures.hpp"

namespace edgegrasp::edge_fw::calib {
namespace {

const std::string kData = std::string(EDGEGRASP_TEST_DATA_DIR) + "/calib/";

std::string sim_text() {
  return to_json_text(testing::sim_topdown());
}

// The text of a valid calibration with one edit applied to its JSON.
template <class Edit>
std::string edited(Edit edit) {
  nlohmann::json j = nlohmann::json::parse(sim_text());
  edit(j);
  return j.dump();
}

TEST(CalibrationJson, ShippedSimTopdown_LoadsAsTheSimulatedCamera) {
  const int8::Result<Calibration> c = load_calibration(kData + "sim_topdown.json");
  ASSERT_TRUE(c) << c.error().describe();
  const Calibration expected = testing::sim_topdown();
  EXPECT_EQ(c->intrinsics.image_width, 320);
  EXPECT_EQ(c->intrinsics.image_height, 240);
  EXPECT_DOUBLE_EQ(c->intrinsics.fx, 277.0);
  EXPECT_TRUE(c->T_base_camera.rotation == expected.T_base_camera.rotation);
  EXPECT_TRUE(c->T_base_camera.translation == expected.T_base_camera.translation);
  EXPECT_NEAR(c->table.height_of(c->T_base_camera.translation), 600.0, 1e-12);
  EXPECT_FALSE(c->description.empty());
}

TEST(CalibrationJson, SaveThenLoad_RoundTripsExactly) {
  Calibration c;
  c.intrinsics = testing::sim_intrinsics();
  c.intrinsics.distortion = {-0.1234567890123, 0.0456, 1e-4, -2e-4, 0.003};
  c.intrinsics.cx = 161.37;
  c.T_base_camera = testing::look_at({151.3, -88.7, 612.9}, {430, 40, 25});
  c.table.normal = Eigen::Vector3d(0.01, -0.02, 1.0).normalized();
  c.table.offset_mm = 24.5;
  c.description = "round trip \"quoted\" ü";
  c.fit = FitSummary{17, 0.412, 1.03};
  const std::string path = ::testing::TempDir() + "calib_round_trip.json";
  ASSERT_TRUE(save_calibration(c, path).ok());
  const int8::Result<Calibration> back = load_calibration(path);
  ASSERT_TRUE(back) << back.error().describe();
  EXPECT_TRUE(back->T_base_camera.rotation == c.T_base_camera.rotation);
  EXPECT_TRUE(back->T_base_camera.translation == c.T_base_camera.translation);
  EXPECT_TRUE(back->table.normal == c.table.normal);
  EXPECT_EQ(back->table.offset_mm, c.table.offset_mm);
  EXPECT_EQ(back->intrinsics.cx, c.intrinsics.cx);
  EXPECT_EQ(back->intrinsics.distortion.k1, c.intrinsics.distortion.k1);
  EXPECT_EQ(back->intrinsics.distortion.k3, c.intrinsics.distortion.k3);
  EXPECT_EQ(back->description, c.description);
  ASSERT_TRUE(back->fit);
  EXPECT_EQ(back->fit->points, 17U);
  EXPECT_EQ(back->fit->max_px, 1.03);
  EXPECT_EQ(to_json_text(*back), to_json_text(c));
  std::remove(path.c_str());
}

TEST(CalibrationJson, Save_RefusesAnInvalidCalibration) {
  Calibration c = testing::sim_topdown();
  c.intrinsics.fx = 0;
  const Error e = save_calibration(c, ::testing::TempDir() + "never_written.json").error();
  EXPECT_EQ(e.where, "intrinsics.fx");
  EXPECT_FALSE(load_calibration(::testing::TempDir() + "never_written.json"));
}

TEST(CalibrationJson, LoadErrors_NameTheField) {
  using nlohmann::json;
  const struct {
    std::string text;
    ErrorCode code;
    const char* field;
  } cases[] = {
      {edited([](json& j) { j.erase("version"); }), int8::ErrorCode::kMissingField, "version"},
      {edited([](json& j) { j["version"] = 2; }), int8::ErrorCode::kBadVersion, "version"},
      {edited([](json& j) { j["version"] = "1"; }), int8::ErrorCode::kBadField, "version"},
      {edited([](json& j) { j["intrinsics"].erase("fx"); }), int8::ErrorCode::kMissingField,
       "intrinsics.fx"},
      {edited([](json& j) { j["intrinsics"]["fx"] = -277; }), int8::ErrorCode::kBadField,
       "intrinsics.fx"},
      {edited([](json& j) { j["intrinsics"]["fy"] = 0; }), int8::ErrorCode::kBadField,
       "intrinsics.fy"},
      {edited([](json& j) { j["intrinsics"]["fx"] = "277"; }), int8::ErrorCode::kBadField,
       "intrinsics.fx"},
      {edited([](json& j) { j["intrinsics"]["cx"] = 400.0; }), int8::ErrorCode::kBadField,
       "intrinsics.cx"},
      {edited([](json& j) { j["intrinsics"]["image_width"] = 320.5; }), int8::ErrorCode::kBadField,
       "intrinsics.image_width"},
      {edited([](json& j) { j["intrinsics"]["image_height"] = 0; }), int8::ErrorCode::kBadField,
       "intrinsics.image_height"},
      {edited([](json& j) { j["intrinsics"]["pixel_origin"] = "middle"; }),
       int8::ErrorCode::kBadField, "intrinsics.pixel_origin"},
      {edited([](json& j) { j["intrinsics"]["distortion"]["k4"] = 0.1; }),
       int8::ErrorCode::kBadField, "intrinsics.distortion.k4"},
      {edited([](json& j) { j["intrinsics"]["distortion"]["k2"] = nullptr; }),
       int8::ErrorCode::kBadField, "intrinsics.distortion.k2"},
      {edited([](json& j) { j.erase("intrinsics"); }), int8::ErrorCode::kMissingField,
       "intrinsics"},
      {edited([](json& j) { j.erase("T_base_camera"); }), int8::ErrorCode::kMissingField,
       "T_base_camera"},
      {edited([](json& j) { j["T_base_camera"]["rotation"][1][0] = -0.9; }),
       int8::ErrorCode::kBadField, "T_base_camera.rotation"},
      {edited([](json& j) { j["T_base_camera"]["rotation"][0][1] = 1.0; }),
       int8::ErrorCode::kBadField, "T_base_camera.rotation"},  // det -1: a reflection
      {edited([](json& j) {
         j["T_base_camera"]["rotation"][2] = {0, 0};
       }),
       int8::ErrorCode::kBadField, "T_base_camera.rotation[2]"},
      {edited([](json& j) { j["T_base_camera"].erase("translation_mm"); }),
       int8::ErrorCode::kMissingField, "T_base_camera.translation_mm"},
      {edited([](json& j) { j["T_base_camera"]["translation_mm"][2] = "600"; }),
       int8::ErrorCode::kBadField, "T_base_camera.translation_mm[2]"},
      {edited([](json& j) {
         j["table"]["normal"] = {0, 0, 0.5};
       }),
       int8::ErrorCode::kBadField, "table.normal"},
      {edited([](json& j) { j["table"]["offset_mm"] = 650; }), int8::ErrorCode::kBadField, "table"},
      {edited([](json& j) { j["table"]["height_mm"] = 10; }), int8::ErrorCode::kBadField, "table"},
      {edited([](json& j) { j["table"].erase("offset_mm"); }), int8::ErrorCode::kMissingField,
       "table.offset_mm"},
      {edited([](json& j) { j["extrinsics"] = json::object(); }), int8::ErrorCode::kBadField,
       "extrinsics"},
      {edited([](json& j) {
         j["fit"] = {{"points", 3}, {"rms_px", -1}, {"max_px", 1}};
       }),
       int8::ErrorCode::kBadField, "fit.rms_px"},
      {"[1, 2]", int8::ErrorCode::kBadField, "(top level)"},
  };
  for (const auto& c : cases) {
    const int8::Result<Calibration> r = parse_calibration(c.text);
    ASSERT_FALSE(r) << c.field;
    EXPECT_EQ(r.error().code, c.code) << c.field << ": " << r.error().describe();
    EXPECT_EQ(r.error().where, c.field) << r.error().describe();
    EXPECT_NE(r.error().describe().find(c.field), std::string::npos);
  }
  const int8::Result<Calibration> not_json = parse_calibration("{\"version\": 1,");
  ASSERT_FALSE(not_json);
  EXPECT_EQ(not_json.error().code, int8::ErrorCode::kParse);
  const int8::Result<Calibration> no_file = load_calibration(kData + "no_such_file.json");
  EXPECT_EQ(no_file.error().code, int8::ErrorCode::kIo);
}

// A rotation written with 7 digits passes and loads as an exact rotation.
TEST(CalibrationJson, RoundedRotation_IsReorthonormalised) {
  const Calibration truth{
      testing::sim_intrinsics(), testing::look_at({150, -90, 620}, {430, 40, 25}), {}, {}, {}};
  const std::string text = edited([&](nlohmann::json& j) {
    for (std::size_t r = 0; r < 3; ++r) {
      for (std::size_t c = 0; c < 3; ++c) {
        const double v = truth.T_base_camera.rotation(static_cast<Eigen::Index>(r),
                                                      static_cast<Eigen::Index>(c));
        j["T_base_camera"]["rotation"][r][c] = std::round(v * 1e7) / 1e7;
      }
    }
  });
  const int8::Result<Calibration> c = parse_calibration(text);
  ASSERT_TRUE(c) << c.error().describe();
  EXPECT_LT(orthonormality_error(c->T_base_camera.rotation), 1e-14);
  EXPECT_LT((c->T_base_camera.rotation - truth.T_base_camera.rotation).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(CalibrationJson, OptionalForms_TableHeightAndCentrePixelOrigin) {
  const std::string text = edited([](nlohmann::json& j) {
    j["table"] = {{"height_mm", 12.5}};
    j["intrinsics"]["pixel_origin"] = "centre";
    j["intrinsics"]["cx"] = 159.5;  // OpenCV's number for the same camera
    j["intrinsics"]["cy"] = 119.5;
    j["intrinsics"].erase("distortion");
  });
  const int8::Result<Calibration> c = parse_calibration(text);
  ASSERT_TRUE(c) << c.error().describe();
  EXPECT_DOUBLE_EQ(c->intrinsics.cx, 160.0);
  EXPECT_DOUBLE_EQ(c->intrinsics.cy, 120.0);
  EXPECT_TRUE(c->intrinsics.distortion.is_zero());
  EXPECT_TRUE(c->table.normal == Eigen::Vector3d::UnitZ());
  EXPECT_DOUBLE_EQ(c->table.offset_mm, 12.5);
  const int8::Result<Calibration> no_table =
      parse_calibration(edited([](nlohmann::json& j) { j.erase("table"); }));
  ASSERT_TRUE(no_table);
  EXPECT_DOUBLE_EQ(no_table->table.offset_mm, 0.0);
}

TEST(CalibrationJson, IntrinsicsFile_NeedsOnlyVersionAndIntrinsics) {
  const int8::Result<Intrinsics> k = load_intrinsics(kData + "sim_intrinsics.json");
  ASSERT_TRUE(k) << k.error().describe();
  EXPECT_DOUBLE_EQ(k->fx, 277.0);
  EXPECT_TRUE(load_intrinsics(kData + "sim_topdown.json"));
  const int8::Result<Intrinsics> bad =
      parse_intrinsics(R"({"version": 1, "intrinsics": {"fx": 1}})");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().where, "intrinsics.image_width");
}

}  // namespace
}  // namespace edgegrasp::edge_fw::calib
