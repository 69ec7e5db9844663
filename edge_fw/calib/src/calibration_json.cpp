#include "edgegrasp/edge_fw/calib/calibration_json.hpp"

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "format.hpp"

namespace edgegrasp::edge_fw::calib {
namespace {

using detail::num;
using nlohmann::json;

std::string join(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

Error bad(const std::string& field, const std::string& message) {
  return Error{ErrorCode::kBadField, field, message};
}

Error missing(const std::string& field) {
  return Error{ErrorCode::kMissingField, field, "required field is missing"};
}

Error require_object(const json& j, const std::string& path) {
  if (!j.is_object()) return bad(path.empty() ? "(top level)" : path, "must be a JSON object");
  return {};
}

// Unknown keys are refused: a misspelt optional field ("distorsion") would otherwise be ignored
// silently and the calibration would be wrong without a word.
Error check_keys(const json& obj, const std::string& path,
                 std::initializer_list<std::string_view> allowed) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool known = false;
    for (std::string_view a : allowed) known = known || it.key() == a;
    if (!known) return bad(join(path, it.key()), "unknown field");
  }
  return {};
}

const json* find(const json& obj, std::string_view key) {
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

Error read_number(const json& obj, const std::string& path, std::string_view key, double& out,
                  bool required) {
  const json* j = find(obj, key);
  if (j == nullptr) return required ? missing(join(path, key)) : Error{};
  if (!j->is_number()) return bad(join(path, key), "must be a number (got " + j->dump() + ")");
  out = j->get<double>();
  return {};
}

Error read_int(const json& obj, const std::string& path, std::string_view key, int& out,
               bool required) {
  const json* j = find(obj, key);
  if (j == nullptr) return required ? missing(join(path, key)) : Error{};
  if (!j->is_number_integer()) {
    return bad(join(path, key), "must be an integer (got " + j->dump() + ")");
  }
  if (j->is_number_unsigned() ? j->get<std::uint64_t>() > std::numeric_limits<int>::max()
                              : (j->get<std::int64_t>() > std::numeric_limits<int>::max() ||
                                 j->get<std::int64_t>() < std::numeric_limits<int>::min())) {
    return bad(join(path, key), "out of range (got " + j->dump() + ")");
  }
  out = j->get<int>();
  return {};
}

Error read_vector(const json& j, const std::string& field, double* out, int n) {
  if (!j.is_array() || j.size() != static_cast<std::size_t>(n)) {
    return bad(field,
               "must be an array of " + std::to_string(n) + " numbers (got " + j.dump() + ")");
  }
  for (int i = 0; i < n; ++i) {
    const json& v = j[static_cast<std::size_t>(i)];
    if (!v.is_number()) {
      return bad(field + "[" + std::to_string(i) + "]", "must be a number (got " + v.dump() + ")");
    }
    out[i] = v.get<double>();
  }
  return {};
}

Error read_vec3(const json& obj, const std::string& path, std::string_view key,
                Eigen::Vector3d& out, bool required) {
  const json* j = find(obj, key);
  if (j == nullptr) return required ? missing(join(path, key)) : Error{};
  double v[3] = {};
  if (Error e = read_vector(*j, join(path, key), v, 3); !e.ok()) return e;
  out = Eigen::Vector3d(v[0], v[1], v[2]);
  return {};
}

// A 3x3 matrix as an array of three rows.
Error read_mat3(const json& obj, const std::string& path, std::string_view key,
                Eigen::Matrix3d& out) {
  const json* j = find(obj, key);
  const std::string field = join(path, key);
  if (j == nullptr) return missing(field);
  if (!j->is_array() || j->size() != 3) {
    return bad(field, "must be an array of 3 rows of 3 numbers (got " + j->dump() + ")");
  }
  for (std::size_t row = 0; row < 3; ++row) {
    double v[3] = {};
    const std::string row_field = field + "[" + std::to_string(row) + "]";
    if (Error e = read_vector((*j)[row], row_field, v, 3); !e.ok()) return e;
    for (int col = 0; col < 3; ++col) out(static_cast<Eigen::Index>(row), col) = v[col];
  }
  return {};
}

Error read_version(const json& top) {
  const json* v = find(top, "version");
  if (v == nullptr) return missing("version");
  if (!v->is_number_integer()) return bad("version", "must be an integer (got " + v->dump() + ")");
  if (v->get<std::int64_t>() != kCalibrationFileVersion) {
    return Error{ErrorCode::kBadVersion, "version",
                 "this build reads version " + std::to_string(kCalibrationFileVersion) + " (got " +
                     v->dump() + ")"};
  }
  return {};
}

Error read_intrinsics(const json& top, Intrinsics& k) {
  const json* j = find(top, "intrinsics");
  const std::string path = "intrinsics";
  if (j == nullptr) return missing(path);
  if (Error e = require_object(*j, path); !e.ok()) return e;
  if (Error e = check_keys(
          *j, path,
          {"image_width", "image_height", "fx", "fy", "cx", "cy", "pixel_origin", "distortion"});
      !e.ok()) {
    return e;
  }
  for (Error e :
       {read_int(*j, path, "image_width", k.image_width, true),
        read_int(*j, path, "image_height", k.image_height, true),
        read_number(*j, path, "fx", k.fx, true), read_number(*j, path, "fy", k.fy, true),
        read_number(*j, path, "cx", k.cx, true), read_number(*j, path, "cy", k.cy, true)}) {
    if (!e.ok()) return e;
  }
  if (const json* origin = find(*j, "pixel_origin")) {
    const std::string field = join(path, "pixel_origin");
    if (!origin->is_string()) return bad(field, "must be \"corner\" or \"centre\"");
    const std::string s = origin->get<std::string>();
    if (s == "centre" || s == "center") {
      // Integer pixel centres (OpenCV, ROS camera_info): the same point is 0.5 px further from
      // our corner origin.
      k.cx += 0.5;
      k.cy += 0.5;
    } else if (s != "corner") {
      return bad(field, "must be \"corner\" or \"centre\" (got \"" + s + "\")");
    }
  }
  if (const json* d = find(*j, "distortion")) {
    const std::string dpath = join(path, "distortion");
    if (Error e = require_object(*d, dpath); !e.ok()) return e;
    if (Error e = check_keys(*d, dpath, {"k1", "k2", "p1", "p2", "k3"}); !e.ok()) return e;
    Distortion& dist = k.distortion;
    for (Error e : {read_number(*d, dpath, "k1", dist.k1, false),
                    read_number(*d, dpath, "k2", dist.k2, false),
                    read_number(*d, dpath, "p1", dist.p1, false),
                    read_number(*d, dpath, "p2", dist.p2, false),
                    read_number(*d, dpath, "k3", dist.k3, false)}) {
      if (!e.ok()) return e;
    }
  }
  return validate(k).error();  // kOk when valid
}

Error read_pose(const json& top, RigidTransform& t) {
  const json* j = find(top, "T_base_camera");
  const std::string path = "T_base_camera";
  if (j == nullptr) return missing(path);
  if (Error e = require_object(*j, path); !e.ok()) return e;
  if (Error e = check_keys(*j, path, {"rotation", "translation_mm"}); !e.ok()) return e;
  if (Error e = read_mat3(*j, path, "rotation", t.rotation); !e.ok()) return e;
  return read_vec3(*j, path, "translation_mm", t.translation, true);
}

Error read_table(const json& top, TablePlane& plane) {
  const json* j = find(top, "table");
  const std::string path = "table";
  if (j == nullptr) return {};  // default: z = 0 in the base frame
  if (Error e = require_object(*j, path); !e.ok()) return e;
  if (Error e = check_keys(*j, path, {"height_mm", "normal", "offset_mm"}); !e.ok()) return e;
  if (find(*j, "height_mm") != nullptr) {
    if (find(*j, "normal") != nullptr || find(*j, "offset_mm") != nullptr) {
      return bad(path, "give either height_mm or normal + offset_mm, not both");
    }
    double h = 0.0;
    if (Error e = read_number(*j, path, "height_mm", h, true); !e.ok()) return e;
    plane = TablePlane::at_height(h);
    return {};
  }
  if (Error e = read_vec3(*j, path, "normal", plane.normal, true); !e.ok()) return e;
  return read_number(*j, path, "offset_mm", plane.offset_mm, true);
}

Error read_fit(const json& top, std::optional<FitSummary>& fit) {
  const json* j = find(top, "fit");
  const std::string path = "fit";
  if (j == nullptr) return {};
  if (Error e = require_object(*j, path); !e.ok()) return e;
  if (Error e = check_keys(*j, path, {"points", "rms_px", "max_px"}); !e.ok()) return e;
  FitSummary s;
  int points = 0;
  for (Error e :
       {read_int(*j, path, "points", points, true), read_number(*j, path, "rms_px", s.rms_px, true),
        read_number(*j, path, "max_px", s.max_px, true)}) {
    if (!e.ok()) return e;
  }
  if (points < 0) return bad(join(path, "points"), "must be >= 0 (got " + num(points) + ")");
  if (s.rms_px < 0.0) return bad(join(path, "rms_px"), "must be >= 0 (got " + num(s.rms_px) + ")");
  if (s.max_px < 0.0) return bad(join(path, "max_px"), "must be >= 0 (got " + num(s.max_px) + ")");
  s.points = static_cast<std::size_t>(points);
  fit = s;
  return {};
}

Result<json> parse_top(std::string_view text) {
  json top;
  try {
    top = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    return Error{ErrorCode::kParse, "", std::string("not valid JSON: ") + e.what()};
  }
  if (Error e = require_object(top, ""); !e.ok()) return e;
  if (Error e = read_version(top); !e.ok()) return e;
  return top;
}

Result<std::string> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Error{ErrorCode::kIo, path, "cannot open for reading"};
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) return Error{ErrorCode::kIo, path, "read failed"};
  return text;
}

// A load error names the field; prefixing the file keeps it findable in a tool's output.
Error in_file(const std::string& path, Error e) {
  e.message += " (in " + path + ")";
  return e;
}

}  // namespace

Result<Calibration> parse_calibration(std::string_view text) {
  Result<json> top = parse_top(text);
  if (!top) return top.error();
  const json& j = *top;
  if (Error e = check_keys(
          j, "", {"version", "description", "intrinsics", "T_base_camera", "table", "fit"});
      !e.ok()) {
    return e;
  }
  Calibration c;
  if (const json* d = find(j, "description")) {
    if (!d->is_string()) return bad("description", "must be a string");
    c.description = d->get<std::string>();
  }
  for (Error e : {read_intrinsics(j, c.intrinsics), read_pose(j, c.T_base_camera),
                  read_table(j, c.table), read_fit(j, c.fit)}) {
    if (!e.ok()) return e;
  }
  if (auto valid = validate(c); !valid) return valid.error();
  // A file written by hand with 6-7 digits passes the 1e-6 check; make it an exact rotation and
  // an exact unit normal. Values saved from memory are left bit for bit as they were.
  if (orthonormality_error(c.T_base_camera.rotation) > 1e-12) {
    c.T_base_camera.rotation = nearest_rotation(c.T_base_camera.rotation);
  }
  if (std::abs(c.table.normal.norm() - 1.0) > 1e-12) c.table.normal.normalize();
  return c;
}

Result<Calibration> load_calibration(const std::string& path) {
  Result<std::string> text = read_file(path);
  if (!text) return text.error();
  Result<Calibration> c = parse_calibration(*text);
  if (!c) return in_file(path, c.error());
  return c;
}

Result<Intrinsics> parse_intrinsics(std::string_view text) {
  Result<json> top = parse_top(text);
  if (!top) return top.error();
  if (Error e = check_keys(
          *top, "", {"version", "description", "intrinsics", "T_base_camera", "table", "fit"});
      !e.ok()) {
    return e;
  }
  Intrinsics k;
  if (Error e = read_intrinsics(*top, k); !e.ok()) return e;
  return k;
}

Result<Intrinsics> load_intrinsics(const std::string& path) {
  Result<std::string> text = read_file(path);
  if (!text) return text.error();
  Result<Intrinsics> k = parse_intrinsics(*text);
  if (!k) return in_file(path, k.error());
  return k;
}

std::string to_json_text(const Calibration& c) {
  using ojson = nlohmann::ordered_json;
  const Intrinsics& k = c.intrinsics;
  ojson top;
  top["version"] = kCalibrationFileVersion;
  if (!c.description.empty()) top["description"] = c.description;
  ojson intr;
  intr["image_width"] = k.image_width;
  intr["image_height"] = k.image_height;
  intr["fx"] = k.fx;
  intr["fy"] = k.fy;
  intr["cx"] = k.cx;
  intr["cy"] = k.cy;
  intr["pixel_origin"] = "corner";
  intr["distortion"] = {{"k1", k.distortion.k1},
                        {"k2", k.distortion.k2},
                        {"p1", k.distortion.p1},
                        {"p2", k.distortion.p2},
                        {"k3", k.distortion.k3}};
  top["intrinsics"] = intr;
  ojson rotation = ojson::array();
  for (int row = 0; row < 3; ++row) {
    const Eigen::Matrix3d& r = c.T_base_camera.rotation;
    rotation.push_back({r(row, 0), r(row, 1), r(row, 2)});
  }
  const Eigen::Vector3d& t = c.T_base_camera.translation;
  top["T_base_camera"] = {{"rotation", rotation}, {"translation_mm", {t.x(), t.y(), t.z()}}};
  const Eigen::Vector3d& n = c.table.normal;
  top["table"] = {{"normal", {n.x(), n.y(), n.z()}}, {"offset_mm", c.table.offset_mm}};
  if (c.fit) {
    top["fit"] = {{"points", c.fit->points}, {"rms_px", c.fit->rms_px}, {"max_px", c.fit->max_px}};
  }
  return top.dump(2) + "\n";
}

Result<void> save_calibration(const Calibration& c, const std::string& path) {
  if (auto valid = validate(c); !valid) return valid.error();
  const std::string text = to_json_text(c);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) return Error{ErrorCode::kIo, path, "cannot open for writing"};
  f << text;
  f.close();
  if (!f) return Error{ErrorCode::kIo, path, "write failed"};
  return {};
}

}  // namespace edgegrasp::edge_fw::calib
