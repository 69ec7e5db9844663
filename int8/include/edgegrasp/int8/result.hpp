#pragma once
// The int8 runtime's error convention, also the edge firmware's (edgegrasp/int8/result.hpp):
// a call that can refuse returns Result<T>, a value or an Error (a code, where it happened and a
// message with the offending value). Nothing crosses an API as an exception, an out-parameter or
// an empty value. The runtime (model files, graph runner, codec v2's hyper path), and on the edge
// io/, the app and edge_calib (calib/) all use it; each has its section of codes below.
#include <cassert>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

namespace edgegrasp::int8 {

enum class ErrorCode : std::uint8_t {
  kOk = 0,
  // The model file (model_loader.hpp), also the image files (io/ppm_file.hpp):
  kTruncated,        ///< the file (or a section, a raster) ends inside a field
  kBadMagic,         ///< not the file type it claims (model magic, PPM "P6")
  kBadVersion,       ///< format_version is not one this loader reads
  kBadHeaderSize,    ///< header_size is not 48
  kSizeMismatch,     ///< total_size disagrees with the file or is out of range
  kCrcMismatch,      ///< CRC32C over the file differs (corrupted)
  kModelIdMismatch,  ///< SHA-256 prefix differs (checked where OpenSSL is available)
  kFieldOutOfRange,  ///< any field outside its valid values (where names it)
  kNonZeroPadding,   ///< padding or reserved bytes not zero
  kBadSection,       ///< wrong tag, order or payload size
  kBadGraph,         ///< single assignment, read-before-write, unread tensors, last op rules
  kTrailingBytes,    ///< bytes after the last section / table
  kUnreadable,       ///< a file cannot be opened or read (where names the path)
  kMalformed,        ///< a text header that does not parse (PPM)
  // Planning and running a graph (model/graph_runner.hpp):
  kInvalidArgument,   ///< input size or thread count out of range, a frame of the wrong size
  kUnsupportedShape,  ///< at this input size an op's output is empty or an ADD's inputs differ,
                      ///< or an op's parameters are not valid for the kernels
  // Coding a frame for the wire (app/frame_encoder.hpp):
  kCodingFailed,  ///< the rANS coder or the JPEG compressor refused the frame (message says why)
  kUnavailable,   ///< the scheme is not in this build (no libturbojpeg, no OpenCV DNN)
  // The calibration (calib/; where names the field or input, kInvalidArgument and kBadVersion
  // above serve it too: NaN/inf, negative width, image size <= 0, camera below the table, ...):
  kRayParallel,   ///< a viewing ray is (nearly) parallel to the plane: no intersection
  kBehindCamera,  ///< the plane lies behind the camera along a ray (the ray points away)
  kOutsideModel,  ///< undistortion did not converge: the pixel is outside the lens model
  kIo,            ///< a file cannot be opened, read or written
  kParse,         ///< not JSON, or a CSV line that is not four numbers
  kMissingField,  ///< a required field is absent (where names it)
  kBadField,      ///< a field has the wrong type, is out of range or unknown (where names it)
  kTooFewPoints,  ///< fewer correspondences than the fit needs (4)
  kDegenerate,    ///< duplicate or collinear points, rank-deficient homography
  kNotConverged,  ///< the refinement did not reach a minimum
};

/// Short stable name ("field out of range"), for logs.
constexpr std::string_view to_string(ErrorCode code) noexcept {
  switch (code) {
    case ErrorCode::kOk:
      return "ok";
    case ErrorCode::kTruncated:
      return "truncated";
    case ErrorCode::kBadMagic:
      return "bad magic";
    case ErrorCode::kBadVersion:
      return "unsupported version";
    case ErrorCode::kBadHeaderSize:
      return "bad header size";
    case ErrorCode::kSizeMismatch:
      return "size mismatch";
    case ErrorCode::kCrcMismatch:
      return "crc mismatch";
    case ErrorCode::kModelIdMismatch:
      return "model id mismatch";
    case ErrorCode::kFieldOutOfRange:
      return "field out of range";
    case ErrorCode::kNonZeroPadding:
      return "non-zero padding or reserved field";
    case ErrorCode::kBadSection:
      return "bad section";
    case ErrorCode::kBadGraph:
      return "bad graph";
    case ErrorCode::kTrailingBytes:
      return "trailing bytes";
    case ErrorCode::kUnreadable:
      return "unreadable file";
    case ErrorCode::kMalformed:
      return "malformed header";
    case ErrorCode::kInvalidArgument:
      return "invalid argument";
    case ErrorCode::kUnsupportedShape:
      return "unsupported shape";
    case ErrorCode::kCodingFailed:
      return "coding failed";
    case ErrorCode::kUnavailable:
      return "not in this build";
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
    case ErrorCode::kTooFewPoints:
      return "too few points";
    case ErrorCode::kDegenerate:
      return "degenerate input";
    case ErrorCode::kNotConverged:
      return "not converged";
  }
  return "unknown error";
}

struct Error {
  ErrorCode code = ErrorCode::kOk;
  std::string where;    ///< "header", "op 3 (CONV)", "entropy table 7", a path, "threads", ...
  std::string message;  ///< what is wrong, with the offending value
  /// kOk: no error (a helper inside a library may return a bare Error as its status).
  bool ok() const noexcept { return code == ErrorCode::kOk; }
  /// "op 3 (CONV): k_h 17 outside [1, 16]", or the message alone when where is empty.
  std::string describe() const { return where.empty() ? message : where + ": " + message; }
};

/// A value or the Error that prevented it. value() on an error is a programming error (asserted).
template <class T>
class Result {
 public:
  Result(T value) : value_(std::move(value)) {}     // NOLINT: implicit by design
  Result(Error error) : error_(std::move(error)) {  // NOLINT: implicit by design
    assert(error_.code != ErrorCode::kOk && "a Result's error must not be kOk");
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
  T& operator*() & { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  /// The error; code kOk when the Result holds a value.
  const Error& error() const noexcept { return error_; }

 private:
  std::optional<T> value_;
  Error error_;
};

/// A call that succeeds with no value or refuses: Result<void>{} is success.
template <>
class Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)) {  // NOLINT: implicit by design
    assert(error_.code != ErrorCode::kOk && "a Result's error must not be kOk");
  }
  bool ok() const noexcept { return error_.code == ErrorCode::kOk; }
  explicit operator bool() const noexcept { return ok(); }
  /// The error; code kOk on success.
  const Error& error() const noexcept { return error_; }

 private:
  Error error_;
};

}  // namespace edgegrasp::int8
