#pragma once
// The electronic data sheet (CiA 306 EDS, version 4.0) of an object dictionary: what CANopen tools
// (CANopenNode's editor, canopend, Lely's dcfgen) load to know a device's objects. Generated from
// the emulator's own table, so the committed hal/emulator/edgegrasp-gripper.eds cannot drift.
#include <cstdint>
#include <string>

#include "edgegrasp/hal/emulator/object_dictionary.hpp"

namespace edgegrasp::hal::emulator {

struct EdsInfo {
  std::string file_name = "edgegrasp-gripper.eds";
  std::string description = "edgegrasp CiA 402 parallel gripper (emulator)";
  std::string vendor_name = "edgegrasp";
  std::string product_name = "edgegrasp-gripper";
  uint8_t node_id = 10;  ///< the id the dictionary was built for ($NODEID defaults subtract it)
  uint8_t rx_pdos = 1;
  uint8_t tx_pdos = 1;
};

/// The EDS text: [FileInfo], [DeviceInfo], object lists, then one section per object and
/// sub-index in index order. Deterministic (no dates), "\n" line ends.
std::string make_eds(const ObjectDictionary& od, const EdsInfo& info);

/// The emulator's EDS: make_eds over GripperNode::make_object_dictionary(NodeConfig{}).
std::string gripper_eds();

}  // namespace edgegrasp::hal::emulator
