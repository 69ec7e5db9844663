#include "edgegrasp/hal/emulator/object_dictionary.hpp"

namespace edgegrasp::hal::emulator {

void ObjectDictionary::add(uint16_t index, uint8_t sub, DataType type, Access access,
                           uint32_t value, std::string_view name, bool mappable) {
  OdEntry e;
  e.value = value;
  e.size = type_size(type);
  e.access = access;
  e.mappable = mappable;
  e.default_value = value;
  e.type = type;
  e.name = name;
  entries_[key(index, sub)] = std::move(e);
}

void ObjectDictionary::add_string(uint16_t index, uint8_t sub, std::string_view name,
                                  std::string_view text) {
  OdEntry e;
  e.size = static_cast<uint8_t>(text.size() > 255 ? 255 : text.size());
  e.access = Access::kConst;
  e.type = DataType::kVisibleString;
  e.name = name;
  e.text = text.substr(0, e.size);
  entries_[key(index, sub)] = std::move(e);
}

std::string ObjectDictionary::object_name(uint16_t index) const {
  if (auto it = object_names_.find(index); it != object_names_.end()) return it->second;
  const OdEntry* e = find(index, 0);
  return e == nullptr ? std::string() : e->name;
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
