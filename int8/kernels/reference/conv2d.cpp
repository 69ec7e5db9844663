#include "edgegrasp/int8/kernels/reference/conv2d.hpp"

#include <cstddef>

namespace edgegrasp::int8::kernels::reference {

void conv2d(const Conv2dParams& p, const Conv2dWeights& w, std::span<const std::int8_t> in,
            std::span<std::int8_t> out) noexcept {
  const std::int32_t in_h = p.in_h;
  const std::int32_t in_w = p.in_w;
  const std::int32_t in_ch = p.in_ch;
  const std::int32_t out_h = conv2d_out_h(p);
  const std::int32_t out_w = conv2d_out_w(p);
  const std::int32_t out_ch = p.out_ch;
  const auto at = [](std::int32_t i) { return static_cast<std::size_t>(i); };

  // Accumulator budget: |in − in_zp| ≤ 255 and |w| ≤ 127, so one tap is ≤ 32 385 in magnitude;
  // k_h·k_w·in_ch ≤ 65 536 taps (conv2d_is_valid) sum to ≤ 2 122 383 360 < 2^31 − 1. The bias is
  // added in uint32 (wrapping, like every SIMD path) so that a bias pushing past int32 gives the
  // same defined result everywhere instead of UB; a sane exporter never gets near it.
  for (std::int32_t out_y = 0; out_y < out_h; ++out_y) {
    for (std::int32_t out_x = 0; out_x < out_w; ++out_x) {
      const std::int32_t in_y0 = out_y * p.stride_h - p.pad_top;
      const std::int32_t in_x0 = out_x * p.stride_w - p.pad_left;
      for (std::int32_t oc = 0; oc < out_ch; ++oc) {
        std::int32_t acc = 0;
        for (std::int32_t filter_y = 0; filter_y < p.k_h; ++filter_y) {
          const std::int32_t in_y = in_y0 + filter_y;
          if (in_y < 0 || in_y >= in_h) continue;  // padding holds in_zp: contributes 0
          for (std::int32_t filter_x = 0; filter_x < p.k_w; ++filter_x) {
            const std::int32_t in_x = in_x0 + filter_x;
            if (in_x < 0 || in_x >= in_w) continue;
            const std::size_t in_base = (at(in_y) * at(in_w) + at(in_x)) * at(in_ch);
            const std::size_t w_base =
                ((at(oc) * at(p.k_h) + at(filter_y)) * at(p.k_w) + at(filter_x)) * at(in_ch);
            for (std::int32_t ic = 0; ic < in_ch; ++ic) {
              acc += (static_cast<std::int32_t>(in[in_base + at(ic)]) - p.in_zp) *
                     static_cast<std::int32_t>(w.weights[w_base + at(ic)]);
            }
          }
        }
        // The bias add wraps like the SIMD paths (defined in uint32); a valid model never wraps.
        acc = static_cast<std::int32_t>(static_cast<std::uint32_t>(acc) +
                                        static_cast<std::uint32_t>(w.bias[at(oc)]));
        const ChannelQuant q{w.multiplier[at(oc)], w.shift[at(oc)], w.neg_multiplier[at(oc)],
                             w.neg_shift[at(oc)]};
        out[(at(out_y) * at(out_w) + at(out_x)) * at(out_ch) + at(oc)] =
            activate(acc, q, p.out_zp, p.act_min, p.act_max);
      }
    }
  }
}

}  // namespace edgegrasp::int8::kernels::reference
