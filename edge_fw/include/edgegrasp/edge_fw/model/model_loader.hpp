#pragma once
// Parses and validates a model file. Every rule of models/FORMAT.md section 4 is checked before
// the bytes are used; the reader never reads outside the given span; a refusal names the field.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "edgegrasp/edge_fw/model/model_file.hpp"

namespace edgegrasp::edge_fw::model {

enum class LoadError : std::uint8_t {
  kOk = 0,
  kTruncated,  // the file (or a section) ends inside a field
  kBadMagic,
  kBadVersion,
  kBadHeaderSize,
  kSizeMismatch,  // total_size disagrees with the file or is out of range
  kCrcMismatch,
  kModelIdMismatch,  // SHA-256 prefix differs (checked where OpenSSL is available)
  kFieldOutOfRange,  // any field outside its valid values
  kNonZeroPadding,   // padding or reserved bytes not zero
  kBadSection,       // wrong tag, order or payload size
  kBadGraph,         // single assignment, read-before-write, unread tensors, last op rules
  kTrailingBytes,    // bytes after the last section / table
  kUnreadable,       // load_model_file: the file cannot be opened or read
};

std::string_view to_string(LoadError e) noexcept;

struct LoadResult {
  std::optional<ModelFile> model;  // set iff error == kOk
  LoadError error = LoadError::kOk;
  std::string where;    // "header", "op 3 (CONV)", "entropy table 7", ...
  std::string message;  // the field and the offending value
  std::string describe() const { return where + ": " + message; }
};

LoadResult load_model(std::span<const std::uint8_t> bytes);
// The same from a file (every robot-side tool reads its .egm here); `where` names the file when
// it cannot be read (kUnreadable).
LoadResult load_model_file(const std::string& path);

// True when this build verifies model_id (SHA-256 needs OpenSSL; the cross builds lack it and
// rely on the CRC32C alone).
bool verifies_model_id() noexcept;

}  // namespace edgegrasp::edge_fw::model
