#include "edgegrasp/edge_fw/calib/arm_message.hpp"

#include <gtest/gtest.h>

#include "calib_fixtures.hpp"

namespace edgegrasp::edge_fw::calib {
namespace {

TEST(ArmMessage, JsonLine_RoundTripsThePose) {
  GraspOptions options;
  options.grasp_height_mm = 35.0;
  const int8::Result<GraspPose> pose =
      to_grasp_pose({120.5, 99.25, 46.2, 12, 0.7}, testing::sim_topdown(), options);
  ASSERT_TRUE(pose);
  const ArmGraspMessage m{42, 1234567890123ULL, *pose};
  const std::string line = to_json_line(m);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  EXPECT_EQ(line.rfind("{\"type\":\"edgegrasp.grasp_pose\",\"version\":1,", 0), 0U) << line;
  const int8::Result<ArmGraspMessage> back = parse_arm_message(line);
  ASSERT_TRUE(back) << back.error().describe();
  EXPECT_EQ(back->frame_seq, 42U);
  EXPECT_EQ(back->capture_time_us, 1234567890123ULL);
  EXPECT_TRUE(back->pose.position_mm == pose->position_mm);
  EXPECT_TRUE(back->pose.orientation == pose->orientation);
  EXPECT_TRUE(back->pose.jaw_points_mm[1] == pose->jaw_points_mm[1]);
  EXPECT_EQ(back->pose.yaw_rad, pose->yaw_rad);
  EXPECT_EQ(back->pose.opening_mm, pose->opening_mm);
  EXPECT_EQ(back->pose.height_above_table_mm, 35.0);
}

TEST(ArmMessage, Parse_RefusesOtherMessages) {
  EXPECT_EQ(parse_arm_message("{\"type\":\"x\",\"version\":1}").error().where, "type");
  EXPECT_EQ(parse_arm_message("{\"type\":\"edgegrasp.grasp_pose\",\"version\":2}").error().code,
            int8::ErrorCode::kBadVersion);
  EXPECT_EQ(parse_arm_message("{\"type\":\"edgegrasp.grasp_pose\",\"version\":1}").error().code,
            int8::ErrorCode::kMissingField);
  EXPECT_EQ(parse_arm_message("not json").error().code, int8::ErrorCode::kParse);
}

TEST(ArmMessage, GripperWidth_IsTheOpeningPlusClearanceInMetres) {
  GraspPose p;
  p.opening_mm = 100.0;
  EXPECT_DOUBLE_EQ(gripper_open_width_m(p, 5.0), 0.110);
  EXPECT_DOUBLE_EQ(gripper_open_width_m(p, -3.0), 0.100);
}

}  // namespace
}  // namespace edgegrasp::edge_fw::calib
