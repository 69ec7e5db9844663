#pragma once
// The edge model file of models/FORMAT.md section 4 (format versions 1 and 2), as the loader
// returns it.

#include <array>
#include <cstdint>
#include <variant>
#include <vector>

#include "edgegrasp/entropy/coding_tables.hpp"
#include "edgegrasp/int8/kernels/add_params.hpp"
#include "edgegrasp/int8/kernels/conv2d_params.hpp"
#include "edgegrasp/int8/kernels/depth_to_space_params.hpp"

namespace edgegrasp::int8::model {

inline constexpr std::uint32_t kFormatVersion = 1;
// Version 2 = version 1 + an int8 tensor input (InputKind::kInt8Tensor) + the D2S op; a file is
// version 2 exactly when it uses one of them.
inline constexpr std::uint32_t kFormatVersion2 = 2;
inline constexpr std::uint32_t kHeaderSize = 48;
inline constexpr std::uint32_t kMaxTotalSize = 16u * 1024u * 1024u;
inline constexpr std::uint32_t kMaxOps = 64;
inline constexpr std::uint32_t kMaxTensors = 256;
inline constexpr std::uint32_t kMaxChannels = 1024;

enum class PadRule : std::uint8_t { kReplicateToMultiple = 0, kNone = 1 };
// Header field input_kind: the uint8 RGB image (preprocessed to tensor 0) or, version 2 only, an
// int8 tensor taken as is (a hyper network's input: the latent symbols, or z).
enum class InputKind : std::uint16_t { kRgbImage = 0, kInt8Tensor = 1 };

struct TensorInfo {
  std::uint32_t channels = 0;
  std::int32_t zero_point = 0;
  float scale = 0.0f;  // informative for the integer path
};

// One CONV2D. `params` has every field but in_h/in_w (they follow from the input size); its zero
// points come from the tensor table. For NONE/RELU neg_multiplier/neg_shift repeat the positive
// pair, so kernels never branch on the activation to find them.
struct ConvOp {
  std::uint32_t in_tensor = 0, out_tensor = 0;
  kernels::Conv2dParams params;
  float leaky_alpha = 0.0f;
  std::vector<std::int8_t> weights;  // OHWI
  std::vector<std::int32_t> bias, multiplier, shift, neg_multiplier, neg_shift;
  kernels::Conv2dWeights views() const noexcept {
    return {weights, bias, multiplier, shift, neg_multiplier, neg_shift};
  }
};

// One residual ADD; for NONE/RELU params.out's negative pair repeats the positive one.
struct AddOp {
  std::uint32_t in1_tensor = 0, in2_tensor = 0, out_tensor = 0;
  kernels::AddParams params;
  float leaky_alpha = 0.0f;
};

// One DEPTH_TO_SPACE (version 2); params.in_h/in_w follow from the input size.
struct DepthToSpaceOp {
  std::uint32_t in_tensor = 0, out_tensor = 0;
  kernels::DepthToSpaceParams params;
};

using Op = std::variant<ConvOp, AddOp, DepthToSpaceOp>;

struct ModelFile {
  std::array<std::uint8_t, 8> model_id{};
  std::uint16_t nominal_h = 0, nominal_w = 0;
  std::uint16_t in_channels = 0;
  std::uint16_t downsample = 0;
  PadRule pad_rule = PadRule::kReplicateToMultiple;
  InputKind input_kind = InputKind::kRgbImage;
  std::uint32_t format_version = kFormatVersion;
  std::vector<TensorInfo> tensors;
  std::vector<Op> ops;
  entropy::CodingTables tables;  // one per latent channel

  const ConvOp& latent_op() const { return std::get<ConvOp>(ops.back()); }
  std::uint32_t latent_channels() const { return tensors[latent_op().out_tensor].channels; }
  float latent_step() const { return tensors[latent_op().out_tensor].scale; }  // Δ
};

}  // namespace edgegrasp::int8::model
