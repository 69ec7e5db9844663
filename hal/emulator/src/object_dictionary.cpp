#include "edgegrasp/hal/emulator/object_dictionary.hpp"

namespace edgegrasp::hal::emulator {

void ObjectDictionary::add(uint16_t index, uint8_t sub, uint8_t size, Access access, uint32_t value,
                           bool mappable) {
  entries_[key(index, sub)] = OdEntry{value, size, access, mappable, value};
}

OdEntry* ObjectDictionary::find(uint16_t index, uint8_t sub) {
  auto it = entries_.find(key(index, sub));
  return it == entries_.end() ? nullptr : &it->second;
}

const OdEntry* ObjectDictionary::find(uint16_t index, uint8_t sub) const {
  auto it = entries_.find(key(index, sub));
  return it == entries_.end() ? nullptr : &it->second;
}

bool ObjectDictionary::has_index(uint16_t index) const {
  auto it = entries_.lower_bound(key(index, 0));
  return it != entries_.end() && (it->first >> 8) == index;
}

uint32_t ObjectDictionary::get(uint16_t index, uint8_t sub) const {
  const OdEntry* e = find(index, sub);
  return e == nullptr ? 0 : e->value;
}

void ObjectDictionary::set(uint16_t index, uint8_t sub, uint32_t value) {
  if (OdEntry* e = find(index, sub)) e->value = value;
}

void ObjectDictionary::reset(uint16_t first, uint16_t last) {
  for (auto& [k, e] : entries_) {
    const uint32_t index = k >> 8;
    if (index >= first && index <= last) e.value = e.default_value;
  }
}

}  // namespace edgegrasp::hal::emulator
