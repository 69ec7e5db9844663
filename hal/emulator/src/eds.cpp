#include "edgegrasp/hal/emulator/eds.hpp"

#include <cstdio>
#include <map>
#include <vector>

#include "edgegrasp/hal/emulator/gripper_node.hpp"

namespace edgegrasp::hal::emulator {
namespace {

std::string hex(uint32_t v, int digits) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%0*X", digits, static_cast<unsigned>(v));
  return b;
}

const char* access_name(Access a) {
  switch (a) {
    case Access::kReadOnly:
      return "ro";
    case Access::kWriteOnly:
      return "wo";
    case Access::kReadWrite:
      return "rw";
    case Access::kConst:
      return "const";
  }
  return "ro";
}

std::string default_value(const OdEntry& e, uint8_t node_id) {
  if (e.type == DataType::kVisibleString) return e.text;
  if (e.node_relative) return "$NODEID+" + hex(e.default_value - node_id, 1);
  switch (e.type) {  // signed types as decimal with their sign, the rest in hex of their width
    case DataType::kInteger8:
      return std::to_string(static_cast<int8_t>(e.default_value));
    case DataType::kInteger16:
      return std::to_string(static_cast<int16_t>(e.default_value));
    case DataType::kInteger32:
      return std::to_string(static_cast<int32_t>(e.default_value));
    default:
      return hex(e.default_value, 2 * e.size);
  }
}

void variable(std::string& out, const std::string& section, const OdEntry& e, uint8_t node_id) {
  out += "[" + section + "]\n";
  out += "ParameterName=" + e.name + "\n";
  out += "ObjectType=0x7\n";
  out += "DataType=" + hex(static_cast<uint16_t>(e.type), 4) + "\n";
  out += std::string("AccessType=") + access_name(e.access) + "\n";
  out += "DefaultValue=" + default_value(e, node_id) + "\n";
  out += std::string("PDOMapping=") + (e.mappable ? "1" : "0") + "\n\n";
}

void object_list(std::string& out, const char* name, const std::vector<uint16_t>& indices) {
  out += std::string("[") + name + "]\n";
  out += "SupportedObjects=" + std::to_string(indices.size()) + "\n";
  for (std::size_t i = 0; i < indices.size(); ++i)
    out += std::to_string(i + 1) + "=" + hex(indices[i], 4) + "\n";
  out += "\n";
}

}  // namespace

std::string make_eds(const ObjectDictionary& od, const EdsInfo& info) {
  // Group the entries by index; an index with only sub-index 0 is a VAR, else a RECORD.
  std::map<uint16_t, std::vector<std::pair<uint8_t, const OdEntry*>>> objects;
  for (const auto& [key, e] : od.entries())
    objects[static_cast<uint16_t>(key >> 8)].emplace_back(static_cast<uint8_t>(key), &e);

  std::vector<uint16_t> mandatory;
  std::vector<uint16_t> optional;
  std::vector<uint16_t> manufacturer;
  for (const auto& [index, subs] : objects) {
    if (index == 0x1000 || index == 0x1001 || index == 0x1018) {
      mandatory.push_back(index);  // CiA 306 §4.5.2: the three every device has
    } else if (index >= 0x2000 && index <= 0x5FFF) {
      manufacturer.push_back(index);
    } else {
      optional.push_back(index);
    }
  }
  const OdEntry* vendor = od.find(0x1018, 1);
  const OdEntry* product = od.find(0x1018, 2);
  const OdEntry* revision = od.find(0x1018, 3);

  std::string out;
  out += "[FileInfo]\n";
  out += "FileName=" + info.file_name + "\n";
  out += "FileVersion=1\nFileRevision=0\nEDSVersion=4.0\n";
  out += "Description=" + info.description + "\n";
  out += "CreatedBy=edgegrasp-gripper-eds (generated from the emulator's object dictionary)\n\n";
  out += "[DeviceInfo]\n";
  out += "VendorName=" + info.vendor_name + "\n";
  out += "VendorNumber=" + hex(vendor != nullptr ? vendor->default_value : 0, 8) + "\n";
  out += "ProductName=" + info.product_name + "\n";
  out += "ProductNumber=" + hex(product != nullptr ? product->default_value : 0, 8) + "\n";
  out += "RevisionNumber=" + hex(revision != nullptr ? revision->default_value : 0, 8) + "\n";
  out += "OrderCode=\n";
  // The emulator runs at whatever bit rate its interface has.
  for (const char* rate : {"10", "20", "50", "125", "250", "500", "800", "1000"})
    out += std::string("BaudRate_") + rate + "=1\n";
  out += "SimpleBootUpMaster=0\nSimpleBootUpSlave=1\nGranularity=8\n";
  out += "DynamicChannelsSupported=0\nGroupMessaging=0\n";
  out += "NrOfRXPDO=" + std::to_string(info.rx_pdos) + "\n";
  out += "NrOfTXPDO=" + std::to_string(info.tx_pdos) + "\n";
  out += "LSS_Supported=0\n\n";
  out += "[DummyUsage]\n";
  for (int i = 1; i <= 7; ++i) out += "Dummy000" + std::to_string(i) + "=0\n";
  out += "\n[Comments]\nLines=0\n\n";
  object_list(out, "MandatoryObjects", mandatory);
  object_list(out, "OptionalObjects", optional);
  object_list(out, "ManufacturerObjects", manufacturer);

  char section[24];
  for (const auto& [index, subs] : objects) {
    std::snprintf(section, sizeof section, "%04X", index);
    if (subs.size() == 1 && subs.front().first == 0) {
      variable(out, section, *subs.front().second, info.node_id);
      continue;
    }
    out += std::string("[") + section + "]\n";
    out += "ParameterName=" + od.object_name(index) + "\n";
    out += "ObjectType=0x9\n";
    out += "SubNumber=" + std::to_string(subs.size()) + "\n\n";
    for (const auto& [sub, e] : subs) {
      std::snprintf(section, sizeof section, "%04Xsub%X", index, sub);
      variable(out, section, *e, info.node_id);
    }
  }
  return out;
}

std::string gripper_eds() {
  const NodeConfig config;
  EdsInfo info;
  info.node_id = config.node_id;
  return make_eds(GripperNode::make_object_dictionary(config), info);
}

}  // namespace edgegrasp::hal::emulator
