#pragma once
// The edge's image encoder: a GraphRunner over an encoder model file (models/FORMAT.md section
// 4), whose last op's output is the latent. Callers that encode frames name it Encoder; the
// runner itself knows nothing specific to encoders.

#include "edgegrasp/int8/model/graph_runner.hpp"

namespace edgegrasp::int8::model {

using Encoder = GraphRunner;

}  // namespace edgegrasp::int8::model
