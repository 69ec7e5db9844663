#pragma once
// The emulator's object dictionary: typed entries (1, 2 or 4 bytes) keyed by index:sub, with
// access rights and PDO mappability, plus the defaults a reset restores.
#include <cstdint>
#include <map>
#include <optional>

namespace edgegrasp::hal::emulator {

enum class Access : uint8_t { kReadOnly, kWriteOnly, kReadWrite, kConst };

struct OdEntry {
  uint32_t value = 0;
  uint8_t size = 4;  ///< bytes: 1, 2 or 4
  Access access = Access::kReadWrite;
  bool mappable = false;
  uint32_t default_value = 0;
};

class ObjectDictionary {
 public:
  void add(uint16_t index, uint8_t sub, uint8_t size, Access access, uint32_t value,
           bool mappable = false);
  OdEntry* find(uint16_t index, uint8_t sub);
  const OdEntry* find(uint16_t index, uint8_t sub) const;
  bool has_index(uint16_t index) const;
  /// The stored value; 0 for missing entries (callers check find() where it matters).
  uint32_t get(uint16_t index, uint8_t sub = 0) const;
  /// Stores without access checks (the device updating its own values).
  void set(uint16_t index, uint8_t sub, uint32_t value);
  /// Restores the defaults of all entries with index in [first, last].
  void reset(uint16_t first, uint16_t last);

 private:
  static uint32_t key(uint16_t index, uint8_t sub) { return (uint32_t{index} << 8) | sub; }
  std::map<uint32_t, OdEntry> entries_;
};

}  // namespace edgegrasp::hal::emulator
