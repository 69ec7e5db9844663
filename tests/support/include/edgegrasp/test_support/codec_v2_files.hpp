#pragma once
// Test helper: codec v2's golden files (tests/data/codec_v2/, training/codec/golden_v2.py), for
// the codec tests that share them: the directory, the vector list of vectors.json and the bundle
// of the golden parts (models/golden/random_model.egm, the golden h_a and h_s, the scale tables
// of tests/data/entropy/indexed/), assembled as section 5 lays it out, and bundle.egc with its id.

#include <cstdint>
#include <string>
#include <vector>

#include "edgegrasp/test_support/codec_bundle_bytes.hpp"
#include "edgegrasp/test_support/golden_files.hpp"

namespace edgegrasp::test_support {

inline std::string codec_v2_dir() {
  return std::string(EDGEGRASP_SOURCE_DIR) + "/tests/data/codec_v2/";
}

struct CodecV2Vector {
  std::string name;
  std::int32_t height = 0, width = 0;
};

// vectors.json as golden_v2.py writes it (json.dumps, indent 1): each vector's "name", "height",
// "width"; nothing else is needed, the file names follow from the name.
inline std::vector<CodecV2Vector> read_codec_v2_vectors() {
  const std::vector<std::uint8_t> b = read_file(codec_v2_dir() + "vectors.json");
  const std::string text(b.begin(), b.end());
  const auto int_after = [&](std::size_t pos, const char* key) {
    const std::size_t k = text.find(key, pos);
    return std::stoi(text.substr(text.find(':', k) + 1));
  };
  std::vector<CodecV2Vector> out;
  for (std::size_t pos = text.find("\"name\""); pos != std::string::npos;
       pos = text.find("\"name\"", pos + 1)) {
    const std::size_t a = text.find('"', text.find(':', pos) + 1);
    CodecV2Vector v;
    v.name = text.substr(a + 1, text.find('"', a + 1) - a - 1);
    v.height = int_after(pos, "\"height\"");
    v.width = int_after(pos, "\"width\"");
    out.push_back(v);
  }
  return out;
}

inline std::vector<std::uint8_t> golden_scale_tables_bytes() {
  return read_file(std::string(EDGEGRASP_SOURCE_DIR) + "/tests/data/entropy/indexed/tables.bin");
}

// bundle.egc, the golden parts as golden_v2.py bundles them.
inline std::vector<std::uint8_t> golden_bundle_bytes() {
  return read_file(codec_v2_dir() + "bundle.egc");
}

// vectors.json's "bundle": {"model_id": "…"} (16 lowercase hex digits).
inline std::string golden_bundle_id_hex() {
  const std::vector<std::uint8_t> b = read_file(codec_v2_dir() + "vectors.json");
  const std::string text(b.begin(), b.end());
  const std::size_t key = text.find("\"model_id\"", text.find("\"bundle\""));
  const std::size_t a = text.find('"', text.find(':', key) + 1);
  return text.substr(a + 1, text.find('"', a + 1) - a - 1);
}

// The golden parts as one bundle, built here from the parts.
inline std::vector<std::uint8_t> assemble_golden_bundle() {
  return test_support::assemble_codec_bundle(
      read_file(golden_dir() + "random_model.egm"), read_file(codec_v2_dir() + "hyper_encoder.egm"),
      read_file(codec_v2_dir() + "hyper_decoder.egm"), golden_scale_tables_bytes());
}

}  // namespace edgegrasp::test_support
