// The edge's LATENT model as configured (app/latent_model.hpp): a path ending .egc or a file with
// the bundle magic selects codec v2, anything else codec v1; the folder of a point resolves to
// encoder_N.egm or, where that is absent, codec_N.egc; each model makes its own FrameEncoder and
// HELLO.
#include "edgegrasp/edge_fw/app/latent_model.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "edgegrasp/edge_fw/codec/latent_frame.hpp"
#include "edgegrasp/test_support/codec_v2_files.hpp"
#include "edgegrasp/test_support/golden_files.hpp"

namespace edgegrasp::edge_fw::app {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

// A fresh folder under the build's temporary directory, removed at the end.
class LatentModelFiles : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() /
                 ("edgegrasp_latent_model_" +
                  std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
                  ::testing::UnitTest::GetInstance()->current_test_info()->name());
  void SetUp() override {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string write(const std::string& name, const Bytes& b) const {
    const fs::path p = dir / name;
    std::ofstream(p, std::ios::binary)
        .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    return p.string();
  }
  Bytes egm = test_support::read_file(test_support::golden_dir() + "random_model.egm");
  Bytes egc = test_support::golden_bundle_bytes();
};

TEST_F(LatentModelFiles, Selection_ByEndingOrMagic) {
  EXPECT_TRUE(int8::codec::selects_codec_bundle("models/codec_v2/codec_1.egc",
                                                egm));                 // by name (then refused)
  EXPECT_TRUE(int8::codec::selects_codec_bundle("codec_1.bin", egc));  // by magic
  EXPECT_FALSE(int8::codec::selects_codec_bundle("models/codec/encoder_1.egm", egm));
  EXPECT_FALSE(int8::codec::selects_codec_bundle("x.egc.bak", egm));
  EXPECT_FALSE(int8::codec::selects_codec_bundle("", {}));
}

TEST_F(LatentModelFiles, Load_SelectsV1OrV2AndRefusesAMisnamedFile) {
  const auto v1 = LatentModel::load(write("encoder_1.egm", egm));
  ASSERT_TRUE(v1) << v1.error().describe();
  EXPECT_FALSE(v1->is_v2());
  EXPECT_EQ(v1->bundle(), nullptr);
  const auto v2 = LatentModel::load(write("codec_1.egc", egc));
  ASSERT_TRUE(v2) << v2.error().describe();
  ASSERT_TRUE(v2->is_v2());
  EXPECT_EQ(v2->encoder().model_id, v1->encoder().model_id);  // the same embedded encoder
  EXPECT_EQ(v2->wire_model_id(), codec::wire_model_id(*v2->bundle()));
  EXPECT_NE(v2->wire_model_id(), v1->wire_model_id());
  // A bundle under any name is still a bundle (its magic).
  const auto renamed = LatentModel::load(write("point1.model", egc));
  ASSERT_TRUE(renamed) << renamed.error().describe();
  EXPECT_TRUE(renamed->is_v2());
  // An encoder file named .egc is read as a bundle and refused by its magic.
  const auto misnamed = LatentModel::load(write("codec_2.egc", egm));
  ASSERT_FALSE(misnamed);
  EXPECT_EQ(misnamed.error().code, ErrorCode::kBadMagic);
  EXPECT_EQ(misnamed.error().where, "bundle header");
  const auto missing = LatentModel::load((dir / "none.egc").string());
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, ErrorCode::kUnreadable);
}

TEST_F(LatentModelFiles, PointPath_PrefersTheEncoderFileElseTheBundle) {
  const std::string folder = dir.string();
  EXPECT_EQ(latent_model_path(folder, 1), folder + "/encoder_1.egm");  // neither: the .egm
  write("codec_1.egc", egc);
  EXPECT_EQ(latent_model_path(folder, 1), folder + "/codec_1.egc");
  write("encoder_1.egm", egm);
  EXPECT_EQ(latent_model_path(folder, 1), folder + "/encoder_1.egm");
  EXPECT_EQ(latent_model_path(folder, 2), folder + "/encoder_2.egm");
}

// Each model makes its own codec's FrameEncoder and HELLO: v2's data starts with the v2 header,
// v1's is the golden v1 stream; HELLO names the file's id.
TEST_F(LatentModelFiles, EachModel_MakesItsCodecsEncoderAndHello) {
  const auto v1 = LatentModel::load(write("encoder_1.egm", egm));
  const auto v2 = LatentModel::load(write("codec_1.egc", egc));
  ASSERT_TRUE(v1 && v2);
  const Bytes rgb = test_support::read_file(test_support::codec_v2_dir() + "a_64x64.rgb");
  protocol::Frame f1, f2;
  auto e1 = v1->make_encoder("latent1", 64, 64, 1);
  auto e2 = v2->make_encoder("latent-v2-1", 64, 64, 1);
  ASSERT_TRUE(e1 && e2);
  ASSERT_TRUE(e1.value()->encode(rgb, 1, f1));
  ASSERT_TRUE(e2.value()->encode(rgb, 1, f2));
  EXPECT_EQ(f2.data, test_support::read_file(test_support::codec_v2_dir() + "a_64x64.frame.bin"));
  EXPECT_NE(f1.data, f2.data);
  EXPECT_EQ(f1.channels, f2.channels);
  EXPECT_EQ(f1.height, f2.height);
  EXPECT_EQ(f1.scale, f2.scale);
  protocol::Hello h1, h2;
  v1->announce(h1);
  v2->announce(h2);
  EXPECT_EQ(h1.model_id, codec::wire_model_id(v1->encoder()));
  EXPECT_EQ(h2.model_id, codec::wire_model_id(*v2->bundle()));
  EXPECT_EQ(h1.latent_channels, h2.latent_channels);
  EXPECT_EQ(h1.downsample, h2.downsample);
}

}  // namespace
}  // namespace edgegrasp::edge_fw::app
