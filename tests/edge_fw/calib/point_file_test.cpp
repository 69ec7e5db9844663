#include "edgegrasp/edge_fw/calib/point_file.hpp"

#include <gtest/gtest.h>

namespace edgegrasp::edge_fw::calib {
namespace {

TEST(PointFile, Parse_HeaderCommentsAndSpaces) {
  const int8::Result<std::vector<PointCorrespondence>> pts = parse_point_csv(
      "# marked on 2024-06-01\n"
      "u, v, x_mm, y_mm\n"
      "\n"
      "10.5,20.25,300,-50   # the first mark\n"
      "  +11 , 1e2 , -0.5 , 7\r\n"
      "12,13,14,15");
  ASSERT_TRUE(pts) << pts.error().describe();
  ASSERT_EQ(pts->size(), 3U);
  EXPECT_EQ((*pts)[0].pixel, Eigen::Vector2d(10.5, 20.25));
  EXPECT_EQ((*pts)[0].table_mm, Eigen::Vector2d(300, -50));
  EXPECT_EQ((*pts)[1].pixel, Eigen::Vector2d(11, 100));
  EXPECT_EQ((*pts)[1].table_mm, Eigen::Vector2d(-0.5, 7));
  EXPECT_EQ((*pts)[2].table_mm, Eigen::Vector2d(14, 15));
}

TEST(PointFile, Parse_NoHeaderIsFine) {
  const auto pts = parse_point_csv("1,2,3,4\n5,6,7,8\n");
  ASSERT_TRUE(pts);
  EXPECT_EQ(pts->size(), 2U);
}

TEST(PointFile, Parse_NamesTheBadLine) {
  for (const char* bad :
       {"1,2,3\n", "1,2,3,4,5\n", "1,2,x,4\n", "1,2,3,nan\n", "1,2,,4\n", "1,2,3,4e999\n"}) {
    const auto pts = parse_point_csv(std::string("u,v,x_mm,y_mm\n1,2,3,4\n# ok\n") + bad);
    ASSERT_FALSE(pts) << bad;
    EXPECT_EQ(pts.error().code, int8::ErrorCode::kParse);
    EXPECT_EQ(pts.error().where, "line 4") << bad;
  }
}

TEST(PointFile, Load_MissingFileIsAnIoError) {
  const auto pts = load_point_csv("/nonexistent/points.csv");
  ASSERT_FALSE(pts);
  EXPECT_EQ(pts.error().code, int8::ErrorCode::kIo);
}

}  // namespace
}  // namespace edgegrasp::edge_fw::calib
