#include "edgegrasp/edge_fw/calib/arm_message.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

namespace edgegrasp::edge_fw::calib {
namespace {

using ojson = nlohmann::ordered_json;
using json = nlohmann::json;

constexpr std::string_view kType = "edgegrasp.grasp_pose";

ojson vec(const Eigen::Vector3d& v) {
  return ojson::array({v.x(), v.y(), v.z()});
}

Error bad(const std::string& field, const std::string& message) {
  return Error{ErrorCode::kBadField, field, message};
}

Error read_vec(const json& top, const char* key, Eigen::Vector3d& out) {
  const auto it = top.find(key);
  if (it == top.end()) return Error{ErrorCode::kMissingField, key, "required field is missing"};
  if (!it->is_array() || it->size() != 3) return bad(key, "must be an array of 3 numbers");
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(*it)[i].is_number()) return bad(key, "must be an array of 3 numbers");
    out(static_cast<Eigen::Index>(i)) = (*it)[i].get<double>();
  }
  return {};
}

Error read_num(const json& top, const char* key, double& out) {
  const auto it = top.find(key);
  if (it == top.end()) return Error{ErrorCode::kMissingField, key, "required field is missing"};
  if (!it->is_number()) return bad(key, "must be a number");
  out = it->get<double>();
  return {};
}

Error read_u64(const json& top, const char* key, std::uint64_t& out) {
  const auto it = top.find(key);
  if (it == top.end()) return Error{ErrorCode::kMissingField, key, "required field is missing"};
  if (!it->is_number_unsigned()) return bad(key, "must be an unsigned integer");
  out = it->get<std::uint64_t>();
  return {};
}

}  // namespace

std::string to_json_line(const ArmGraspMessage& m) {
  const GraspPose& p = m.pose;
  ojson j;
  j["type"] = kType;
  j["version"] = kArmMessageVersion;
  j["frame_seq"] = m.frame_seq;
  j["capture_time_us"] = m.capture_time_us;
  j["position_mm"] = vec(p.position_mm);
  j["approach"] = vec(p.approach);
  j["closing_axis"] = vec(p.closing_axis);
  j["yaw_rad"] = p.yaw_rad;
  ojson rows = ojson::array();
  for (int r = 0; r < 3; ++r) {
    rows.push_back({p.orientation(r, 0), p.orientation(r, 1), p.orientation(r, 2)});
  }
  j["orientation"] = rows;
  j["opening_mm"] = p.opening_mm;
  j["plate_mm"] = p.plate_mm;
  j["height_above_table_mm"] = p.height_above_table_mm;
  j["jaw_points_mm"] = ojson::array({vec(p.jaw_points_mm[0]), vec(p.jaw_points_mm[1])});
  return j.dump();
}

Result<ArmGraspMessage> parse_arm_message(std::string_view line) {
  json j;
  try {
    j = json::parse(line.begin(), line.end());
  } catch (const json::parse_error& e) {
    return Error{ErrorCode::kParse, "", std::string("not valid JSON: ") + e.what()};
  }
  if (!j.is_object()) return bad("(top level)", "must be a JSON object");
  const auto type = j.find("type");
  if (type == j.end() || !type->is_string() || type->get<std::string>() != kType) {
    return bad("type", "must be \"edgegrasp.grasp_pose\"");
  }
  const auto version = j.find("version");
  if (version == j.end() || !version->is_number_integer() ||
      version->get<std::int64_t>() != kArmMessageVersion) {
    return Error{ErrorCode::kBadVersion, "version", "this build reads version 1"};
  }
  ArmGraspMessage m;
  GraspPose& p = m.pose;
  for (Error e :
       {read_u64(j, "frame_seq", m.frame_seq), read_u64(j, "capture_time_us", m.capture_time_us),
        read_vec(j, "position_mm", p.position_mm), read_vec(j, "approach", p.approach),
        read_vec(j, "closing_axis", p.closing_axis), read_num(j, "yaw_rad", p.yaw_rad),
        read_num(j, "opening_mm", p.opening_mm), read_num(j, "plate_mm", p.plate_mm),
        read_num(j, "height_above_table_mm", p.height_above_table_mm)}) {
    if (!e.ok()) return e;
  }
  const auto rows = j.find("orientation");
  if (rows == j.end()) return Error{ErrorCode::kMissingField, "orientation", "missing"};
  if (!rows->is_array() || rows->size() != 3) return bad("orientation", "must be 3 rows of 3");
  for (std::size_t r = 0; r < 3; ++r) {
    const json& row = (*rows)[r];
    if (!row.is_array() || row.size() != 3) return bad("orientation", "must be 3 rows of 3");
    for (std::size_t c = 0; c < 3; ++c) {
      if (!row[c].is_number()) return bad("orientation", "must be 3 rows of 3 numbers");
      p.orientation(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
          row[c].get<double>();
    }
  }
  const auto jaws = j.find("jaw_points_mm");
  if (jaws == j.end()) return Error{ErrorCode::kMissingField, "jaw_points_mm", "missing"};
  if (!jaws->is_array() || jaws->size() != 2) return bad("jaw_points_mm", "must be 2 points");
  for (std::size_t k = 0; k < 2; ++k) {
    json holder = {{"jaw", (*jaws)[k]}};
    if (Error e = read_vec(holder, "jaw", p.jaw_points_mm[k]); !e.ok()) {
      return bad("jaw_points_mm", "must be 2 arrays of 3 numbers");
    }
  }
  if (!(p.opening_mm >= 0.0)) return bad("opening_mm", "must be >= 0");
  return m;
}

double gripper_open_width_m(const GraspPose& pose, double clearance_mm) {
  return (pose.opening_mm + 2.0 * std::max(clearance_mm, 0.0)) * 1e-3;
}

}  // namespace edgegrasp::edge_fw::calib
