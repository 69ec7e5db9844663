#pragma once
// The edge's error convention is the int8 runtime's (edgegrasp/int8/result.hpp): the firmware's
// calls (io/, calib/, app/) refuse with the same Result<T> and Error the runtime returns, so a
// runtime refusal crosses the app unchanged. The codes of io/, app/ and calib/ are in that enum.
#include "edgegrasp/int8/result.hpp"

namespace edgegrasp::edge_fw {

using int8::Error;
using int8::ErrorCode;
using int8::Result;
using int8::to_string;

}  // namespace edgegrasp::edge_fw
