#pragma once
// Parses and validates a model file. Every rule of models/FORMAT.md section 4 is checked before
// the bytes are used; the reader never reads outside the given span; a refusal names the field.

#include <cstdint>
#include <span>
#include <string>

#include "edgegrasp/int8/model/model_file.hpp"
#include "edgegrasp/int8/result.hpp"

namespace edgegrasp::int8::model {

// The model, or the first rule it breaks: the code (kTruncated .. kTrailingBytes), where
// ("header", "op 3 (CONV)", "entropy table 7", ...) and the field with the offending value.
Result<ModelFile> load_model(std::span<const std::uint8_t> bytes);
// The same from a file (every robot-side tool reads its .egm here); a file that cannot be opened
// or read is kUnreadable with `where` naming the path.
Result<ModelFile> load_model_file(const std::string& path);

// True when this build verifies model_id (SHA-256 needs OpenSSL; the cross builds lack it and
// rely on the CRC32C alone).
bool verifies_model_id() noexcept;

}  // namespace edgegrasp::int8::model
