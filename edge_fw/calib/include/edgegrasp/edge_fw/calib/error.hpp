#pragma once
// The error convention of edge_calib: every call that can refuse returns an Error (a code, the
// field or input it is about, and a message with the offending value) or a Result<T> holding
// either a value or such an Error. Nothing here throws.
#include <cassert>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace edgegrasp::edge_fw::calib {

enum class ErrorCode : std::uint8_t {
  kOk = 0,
  kInvalidArgument,  ///< NaN/inf, negative width, image size <= 0, camera below the table, ...
  kRayParallel,      ///< a viewing ray is (nearly) parallel to the plane: no intersection
  kBehindCamera,     ///< the plane lies behind the camera along a ray (the ray points away)
  kOutsideModel,     ///< undistortion did not converge: the pixel is outside the lens model
  kIo,               ///< a file cannot be opened, read or written
  kParse,            ///< not JSON, or a CSV line that is not four numbers
  kMissingField,     ///< a required field is absent (field names it)
  kBadField,         ///< a field has the wrong type, is out of range or unknown (field names it)
  kBadVersion,       ///< "version" is not one this build reads
  kTooFewPoints,     ///< fewer correspondences than the fit needs (4)
  kDegenerate,       ///< duplicate or collinear points, rank-deficient homography
  kNotConverged,     ///< the refinement did not reach a minimum
};

std::string_view to_string(ErrorCode code) noexcept;

struct Error {
  ErrorCode code = ErrorCode::kOk;
  std::string field;    ///< "intrinsics.fx", "points line 7", "grasp.width", ... (may be empty)
  std::string message;  ///< what is wrong, with the value
  bool ok() const noexcept { return code == ErrorCode::kOk; }
  /// "intrinsics.fx: must be > 0 (got -3)", or the message alone when no field applies.
  std::string describe() const { return field.empty() ? message : field + ": " + message; }
};

inline Error make_error(ErrorCode code, std::string field, std::string message) {
  return Error{code, std::move(field), std::move(message)};
}

/// A value or the Error that prevented it. value() on an error is a programming error (asserted).
template <class T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}     // NOLINT: implicit by design
  Result(Error error) : error_(std::move(error)) {  // NOLINT: implicit by design
    assert(!error_.ok() && "a Result's error must not be kOk");
  }
  bool ok() const noexcept { return value_.has_value(); }
  explicit operator bool() const noexcept { return ok(); }
  const T& value() const& {
    assert(ok());
    return *value_;
  }
  T& value() & {
    assert(ok());
    return *value_;
  }
  T&& value() && {
    assert(ok());
    return std::move(*value_);
  }
  const T& operator*() const& { return value(); }
  const T* operator->() const { return &value(); }
  /// The error; code kOk when the Result holds a value.
  const Error& error() const noexcept { return error_; }

 private:
  std::optional<T> value_;
  Error error_;
};

}  // namespace edgegrasp::edge_fw::calib
