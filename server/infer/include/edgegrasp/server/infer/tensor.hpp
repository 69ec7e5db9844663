#pragma once
// The server's tensors are the detector's (detect/tensor.hpp): one type from the backends through
// the pipeline to the two-stage detector.
#include "edgegrasp/detect/tensor.hpp"

namespace edgegrasp::server::infer {

using detect::Tensor;

}  // namespace edgegrasp::server::infer
