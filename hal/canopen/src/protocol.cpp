#include "edgegrasp/hal/canopen/protocol.hpp"

namespace edgegrasp::hal::canopen {

std::string_view sdo_abort_text(uint32_t code) {
  switch (code) {
    case kAbortToggle:
      return "toggle bit not alternated";
    case kAbortTimeout:
      return "SDO protocol timed out";
    case kAbortCommand:
      return "command specifier not valid or unknown";
    case kAbortOutOfMemory:
      return "out of memory";
    case kAbortUnsupportedAccess:
      return "unsupported access to an object";
    case kAbortWriteOnly:
      return "attempt to read a write only object";
    case kAbortReadOnly:
      return "attempt to write a read only object";
    case kAbortNoObject:
      return "object does not exist in the object dictionary";
    case kAbortNotMappable:
      return "object cannot be mapped to the PDO";
    case kAbortMappingLength:
      return "mapped objects exceed the PDO length";
    case kAbortLength:
      return "data type does not match, length of service parameter does not match";
    case kAbortNoSubindex:
      return "sub-index does not exist";
    case kAbortValueRange:
      return "invalid value for parameter";
    case kAbortGeneral:
      return "general error";
    case kAbortDeviceState:
      return "data cannot be transferred because of the present device state";
    default:
      return "unknown";
  }
}

}  // namespace edgegrasp::hal::canopen
