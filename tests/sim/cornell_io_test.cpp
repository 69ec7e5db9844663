#include "edgegrasp/sim/cornell_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <stdexcept>

#include "edgegrasp/sim/scene.hpp"

namespace s = edgegrasp::sim;

TEST(CornellIo, RoundTrip_GeneratedScenePreservesEveryRectangle) {
  // Given a generated scene, when its rectangles go through a cpos file and back,
  // then centre, size and angle survive to the file's 3 decimals.
  s::SceneConfig config;
  config.min_objects = 4;
  config.max_objects = 6;
  const auto scene = s::generate_scene(config, 77);
  ASSERT_FALSE(scene.grasps.empty());
  const auto path = std::filesystem::temp_directory_path() / "edgegrasp_cornell_io_test_cpos.txt";
  s::write_text_file(path, s::format_cornell_rectangles(scene.grasps));
  const auto back = s::parse_cornell_rectangles(s::read_text_file(path));
  std::filesystem::remove(path);
  ASSERT_EQ(back.size(), scene.grasps.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    const auto& a = scene.grasps[i];
    const auto& b = back[i];
    EXPECT_NEAR(a.centre.x, b.centre.x, 2e-3);
    EXPECT_NEAR(a.centre.y, b.centre.y, 2e-3);
    EXPECT_NEAR(a.width, b.width, 3e-3);
    EXPECT_NEAR(a.height, b.height, 3e-3);
    EXPECT_NEAR(std::abs(s::wrap_half_turn(a.angle - b.angle)), 0.0, 1e-3);
  }
}

TEST(CornellIo, Parse_KnownRectangleGivesItsParameters) {
  // p0->p1 along the opening (10 px along +y), p1->p2 along the plate (4 px along -x).
  const auto rects = s::parse_cornell_rectangles("12 10\n12 20\n8 20\n8 10\n");
  ASSERT_EQ(rects.size(), 1U);
  EXPECT_DOUBLE_EQ(rects[0].centre.x, 10.0);
  EXPECT_DOUBLE_EQ(rects[0].centre.y, 15.0);
  EXPECT_DOUBLE_EQ(rects[0].width, 10.0);
  EXPECT_DOUBLE_EQ(rects[0].height, 4.0);
  EXPECT_NEAR(rects[0].angle, -std::numbers::pi / 2, 1e-12);  // +90 deg wraps to -90 deg
}

TEST(CornellIo, Parse_SkipsRectanglesWithNaNLikeTheRealDataset) {
  const auto rects = s::parse_cornell_rectangles("NaN NaN\n1 1\n1 2\n0 2\n0 0\n4 0\n4 2\n0 2\n");
  ASSERT_EQ(rects.size(), 1U);
  EXPECT_DOUBLE_EQ(rects[0].width, 4.0);
}

TEST(CornellIo, Parse_RejectsMalformedAndTruncatedText) {
  EXPECT_THROW(s::parse_cornell_rectangles("1 2\n3 x4\n5 6\n7 8\n"), std::runtime_error);
  EXPECT_THROW(s::parse_cornell_rectangles("1 2 3\n"), std::runtime_error);
  EXPECT_THROW(s::parse_cornell_rectangles("1 2\n3 4\n5 6\n"), std::runtime_error);
  EXPECT_TRUE(s::parse_cornell_rectangles("\n\n").empty());
}

TEST(CornellIo, ReadTextFile_MissingFileThrows) {
  EXPECT_THROW(s::read_text_file("/nonexistent/edgegrasp/cpos.txt"), std::runtime_error);
}
