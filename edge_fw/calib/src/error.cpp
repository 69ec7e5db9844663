#include "edgegrasp/edge_fw/calib/error.hpp"

namespace edgegrasp::edge_fw::calib {

std::string_view to_string(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::kOk:
      return "ok";
    case ErrorCode::kInvalidArgument:
      return "invalid argument";
    case ErrorCode::kRayParallel:
      return "ray parallel to the plane";
    case ErrorCode::kBehindCamera:
      return "plane behind the camera";
    case ErrorCode::kOutsideModel:
      return "outside the lens model";
    case ErrorCode::kIo:
      return "i/o error";
    case ErrorCode::kParse:
      return "parse error";
    case ErrorCode::kMissingField:
      return "missing field";
    case ErrorCode::kBadField:
      return "bad field";
    case ErrorCode::kBadVersion:
      return "unsupported version";
    case ErrorCode::kTooFewPoints:
      return "too few points";
    case ErrorCode::kDegenerate:
      return "degenerate input";
    case ErrorCode::kNotConverged:
      return "not converged";
  }
  return "unknown";
}

}  // namespace edgegrasp::edge_fw::calib
