#pragma once
// The emulator's object dictionary: typed entries keyed by index:sub, with names, access rights
// and PDO mappability, plus the defaults a reset restores. The same table answers SDO requests
// and generates the EDS (eds.hpp), so the two cannot drift apart.
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace edgegrasp::hal::emulator {

enum class Access : uint8_t { kReadOnly, kWriteOnly, kReadWrite, kConst };

/// CiA 301 data type indices (table 44) of the types this dictionary holds.
enum class DataType : uint16_t {
  kInteger8 = 0x0002,
  kInteger16 = 0x0003,
  kInteger32 = 0x0004,
  kUnsigned8 = 0x0005,
  kUnsigned16 = 0x0006,
  kUnsigned32 = 0x0007,
  kVisibleString = 0x0009,
};

/// Bytes of a numeric type (1, 2 or 4); 0 for VISIBLE_STRING (its length is the text's).
constexpr uint8_t type_size(DataType type) {
  switch (type) {
    case DataType::kInteger8:
    case DataType::kUnsigned8:
      return 1;
    case DataType::kInteger16:
    case DataType::kUnsigned16:
      return 2;
    case DataType::kInteger32:
    case DataType::kUnsigned32:
      return 4;
    case DataType::kVisibleString:
      return 0;
  }
  return 0;
}

struct OdEntry {
  uint32_t value = 0;
  uint8_t size = 4;  ///< bytes: 1, 2 or 4; a string's length (up to 255)
  Access access = Access::kReadWrite;
  bool mappable = false;
  uint32_t default_value = 0;
  DataType type = DataType::kUnsigned32;
  std::string name;
  std::string text;            ///< VISIBLE_STRING entries: the (constant) text
  bool node_relative = false;  ///< the default is a base plus the node id (COB-IDs)
};

class ObjectDictionary {
 public:
  /// A numeric entry; its size follows from `type`.
  void add(uint16_t index, uint8_t sub, DataType type, Access access, uint32_t value,
           std::string_view name, bool mappable = false);
  /// A constant VISIBLE_STRING entry.
  void add_string(uint16_t index, uint8_t sub, std::string_view name, std::string_view text);
  /// Names an object with sub-indices (a record/array); its entries are named by add().
  void name_object(uint16_t index, std::string_view name) { object_names_[index] = name; }
  /// The object's name: name_object()'s, else its sub-index 0 entry's.
  std::string object_name(uint16_t index) const;

  OdEntry* find(uint16_t index, uint8_t sub);
  const OdEntry* find(uint16_t index, uint8_t sub) const;
  bool has_index(uint16_t index) const;
  /// The stored value; 0 for missing entries (callers check find() where it matters).
  uint32_t get(uint16_t index, uint8_t sub = 0) const;
  /// Stores without access checks (the device updating its own values).
  void set(uint16_t index, uint8_t sub, uint32_t value);
  /// Restores the defaults of all entries with index in [first, last].
  void reset(uint16_t first, uint16_t last);

  /// Every entry in index:sub order; the key is (index << 8) | sub.
  const std::map<uint32_t, OdEntry>& entries() const { return entries_; }
  static uint32_t key(uint16_t index, uint8_t sub) { return (uint32_t{index} << 8) | sub; }

 private:
  std::map<uint32_t, OdEntry> entries_;
  std::map<uint16_t, std::string> object_names_;
};

}  // namespace edgegrasp::hal::emulator
