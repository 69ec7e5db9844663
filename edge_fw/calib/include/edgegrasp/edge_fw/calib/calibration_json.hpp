#pragma once
// The calibration file (JSON, "version": 1; edge_fw/calib/README.md documents every field).
// Loading checks every field and names the first one that is missing, of the wrong type, out of
// range or unknown ("intrinsics.fx", "T_base_camera.rotation", ...).
#include <string>
#include <string_view>

#include "edgegrasp/edge_fw/calib/calibration.hpp"
#include "edgegrasp/edge_fw/calib/intrinsics.hpp"
#include "edgegrasp/edge_fw/result.hpp"

namespace edgegrasp::edge_fw::calib {

inline constexpr int kCalibrationFileVersion = 1;

/// A complete calibration: version, intrinsics and T_base_camera required; table optional
/// (default z = 0); description and fit optional. The rotation is re-orthonormalised (SVD) after
/// it passed the 1e-6 check, so a file written with few digits loads as an exact rotation.
Result<Calibration> parse_calibration(std::string_view json_text);
Result<Calibration> load_calibration(const std::string& path);

/// Only "version" and "intrinsics" are required (an intrinsics file, or a full calibration file
/// whose other sections are checked for unknown keys only at the top level).
Result<Intrinsics> parse_intrinsics(std::string_view json_text);
Result<Intrinsics> load_intrinsics(const std::string& path);

/// Pretty-printed JSON (2-space indent, doubles with round-trip precision, pixel_origin
/// "corner"). parse_calibration(to_json_text(c)) gives c back exactly.
std::string to_json_text(const Calibration& calibration);
/// Writes to_json_text to path (validated first: an invalid calibration is never written).
Result<void> save_calibration(const Calibration& calibration, const std::string& path);

}  // namespace edgegrasp::edge_fw::calib
