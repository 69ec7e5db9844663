#include "edgegrasp/int8/model/model_loader.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "edgegrasp/protocol/crc32c.hpp"

#if EDGEGRASP_INT8_HAVE_OPENSSL
#include <openssl/sha.h>
#endif

namespace edgegrasp::int8::model {
namespace {

using kernels::Activation;

// Inside the parser only, the first refusal unwinds to load_model() as a thrown Error (every
// check is one line that way); load_model() returns it.
[[noreturn]] void refuse(ErrorCode e, std::string where, std::string message) {
  throw Error{e, std::move(where), std::move(message)};
}
void check(bool ok, ErrorCode e, const std::string& where, const std::string& message) {
  if (!ok) refuse(e, where, message);
}

// Bounds-checked little-endian reader over [pos, end) of the file.
class Reader {
 public:
  Reader(std::span<const std::uint8_t> data, std::size_t pos, std::size_t end, std::string where)
      : data_(data), pos_(pos), end_(end), where_(std::move(where)) {}

  const std::string& where() const { return where_; }
  std::size_t left() const { return end_ - pos_; }
  std::size_t pos() const { return pos_; }

  std::span<const std::uint8_t> take(std::size_t n, const char* what) {
    check(n <= left(), ErrorCode::kTruncated, where_, std::string("truncated reading ") + what);
    const auto s = data_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  std::uint8_t u8(const char* what) { return take(1, what)[0]; }
  std::uint16_t u16(const char* what) {
    const auto b = take(2, what);
    return static_cast<std::uint16_t>(b[0] | (b[1] << 8));
  }
  std::uint32_t u32(const char* what) {
    const auto b = take(4, what);
    return static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8) |
           (static_cast<std::uint32_t>(b[2]) << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
  }
  std::int32_t i32(const char* what) { return static_cast<std::int32_t>(u32(what)); }
  float f32(const char* what) { return std::bit_cast<float>(u32(what)); }
  // Zero bytes up to the next multiple of 4 of the file offset.
  void padding(const char* what) {
    const std::size_t n = (4 - pos_ % 4) % 4;
    for (const std::uint8_t b : take(n, what)) {
      check(b == 0, ErrorCode::kNonZeroPadding, where_,
            std::string("non-zero padding after ") + what);
    }
  }
  void reserved_zero(std::size_t n, const char* what) {
    for (const std::uint8_t b : take(n, what)) {
      check(b == 0, ErrorCode::kNonZeroPadding, where_, std::string(what) + " not 0");
    }
  }

 private:
  std::span<const std::uint8_t> data_;
  std::size_t pos_;
  std::size_t end_;
  std::string where_;
};

std::string num(std::int64_t v) {
  return std::to_string(v);
}

void check_range(std::int64_t v, std::int64_t lo, std::int64_t hi, const std::string& where,
                 const std::string& field) {
  check(lo <= v && v <= hi, ErrorCode::kFieldOutOfRange, where,
        field + " " + num(v) + " outside [" + num(lo) + ", " + num(hi) + "]");
}

void check_quant(std::int32_t m, std::int32_t s, const std::string& where, const std::string& f) {
  check_range(m, std::int64_t{1} << 30, (std::int64_t{1} << 31) - 1, where, f + " multiplier");
  check_range(s, -31, 0, where, f + " shift");
}

Activation check_activation(std::uint8_t act, std::int32_t act_min, std::int32_t act_max,
                            float alpha, std::int32_t out_zp, const std::string& where) {
  check_range(act, 0, 2, where, "activation");
  check(-128 <= act_min && act_min <= act_max && act_max <= 127, ErrorCode::kFieldOutOfRange, where,
        "act_min/act_max " + num(act_min) + "/" + num(act_max) + " invalid");
  const auto a = static_cast<Activation>(act);
  if (a == Activation::kRelu) {
    check(act_min == out_zp, ErrorCode::kFieldOutOfRange, where,
          "RELU act_min " + num(act_min) + " != output zero point " + num(out_zp));
  }
  if (a == Activation::kLeakyRelu) {
    check(std::isfinite(alpha) && alpha > 0.0f && alpha < 1.0f, ErrorCode::kFieldOutOfRange, where,
          "leaky_alpha not in (0, 1)");
  } else {
    check(alpha == 0.0f, ErrorCode::kFieldOutOfRange, where,
          "leaky_alpha must be 0 unless LEAKY_RELU");
  }
  return a;
}

struct Graph {
  std::vector<bool> written, read;
  std::uint32_t count = 0;
  const TensorInfo& use(std::uint32_t t, const std::vector<TensorInfo>& tensors,
                        const std::string& where, const char* field) {
    check(t < count && written[t], ErrorCode::kBadGraph, where,
          std::string(field) + " " + num(t) + " not yet written");
    read[t] = true;
    return tensors[t];
  }
  const TensorInfo& produce(std::uint32_t t, const std::vector<TensorInfo>& tensors,
                            const std::string& where) {
    check(t > 0 && t < count && !written[t], ErrorCode::kBadGraph, where,
          "out_tensor " + num(t) + " invalid or written twice");
    written[t] = true;
    return tensors[t];
  }
};

std::vector<std::int32_t> read_i32s(Reader& r, std::size_t n, const char* what) {
  std::vector<std::int32_t> v(n);
  for (auto& x : v) x = r.i32(what);
  return v;
}

ConvOp read_conv(Reader& r, std::uint32_t payload, const std::vector<TensorInfo>& tensors,
                 Graph& g) {
  const std::string& w = r.where();
  ConvOp op;
  op.in_tensor = r.u32("in_tensor");
  op.out_tensor = r.u32("out_tensor");
  const TensorInfo& tin = g.use(op.in_tensor, tensors, w, "in_tensor");
  const TensorInfo& tout = g.produce(op.out_tensor, tensors, w);
  auto& p = op.params;
  p.k_h = r.u8("k_h");
  p.k_w = r.u8("k_w");
  p.stride_h = r.u8("stride_h");
  p.stride_w = r.u8("stride_w");
  p.pad_top = r.u8("pad_top");
  p.pad_bottom = r.u8("pad_bottom");
  p.pad_left = r.u8("pad_left");
  p.pad_right = r.u8("pad_right");
  p.in_ch = r.u16("in_ch");
  p.out_ch = r.u16("out_ch");
  const std::uint8_t act = r.u8("activation");
  r.reserved_zero(3, "reserved bytes after activation");
  p.act_min = r.i32("act_min");
  p.act_max = r.i32("act_max");
  op.leaky_alpha = r.f32("leaky_alpha");
  r.reserved_zero(4, "reserved word");

  check_range(p.k_h, 1, 16, w, "k_h");
  check_range(p.k_w, 1, 16, w, "k_w");
  check_range(p.stride_h, 1, p.k_h, w, "stride_h");
  check_range(p.stride_w, 1, p.k_w, w, "stride_w");
  check_range(p.pad_top, 0, p.k_h - 1, w, "pad_top");
  check_range(p.pad_bottom, 0, p.k_h - 1, w, "pad_bottom");
  check_range(p.pad_left, 0, p.k_w - 1, w, "pad_left");
  check_range(p.pad_right, 0, p.k_w - 1, w, "pad_right");
  check(static_cast<std::uint32_t>(p.in_ch) == tin.channels, ErrorCode::kFieldOutOfRange, w,
        "in_ch " + num(p.in_ch) + " != channels of in_tensor (" + num(tin.channels) + ")");
  check(static_cast<std::uint32_t>(p.out_ch) == tout.channels, ErrorCode::kFieldOutOfRange, w,
        "out_ch " + num(p.out_ch) + " != channels of out_tensor (" + num(tout.channels) + ")");
  const std::int64_t taps = std::int64_t{p.k_h} * p.k_w * p.in_ch;
  check(taps <= 65536, ErrorCode::kFieldOutOfRange, w,
        "filter has " + num(taps) + " taps, more than 65536 (k_h·k_w·in_ch)");
  p.in_zp = tin.zero_point;
  p.out_zp = tout.zero_point;
  p.activation = check_activation(act, p.act_min, p.act_max, op.leaky_alpha, p.out_zp, w);

  const auto oc = static_cast<std::size_t>(p.out_ch);
  const auto n_weights = oc * static_cast<std::size_t>(taps);
  const std::size_t arrays = p.activation == Activation::kLeakyRelu ? 5 : 3;
  const std::size_t expected = 40 + (n_weights + 3) / 4 * 4 + 4 * oc * arrays;
  check(payload == expected, ErrorCode::kBadSection, w,
        "payload_size " + num(payload) + " != " + num(static_cast<std::int64_t>(expected)));
  const auto wbytes = r.take(n_weights, "weights");
  op.weights.resize(n_weights);
  for (std::size_t i = 0; i < n_weights; ++i) {
    op.weights[i] = static_cast<std::int8_t>(wbytes[i]);
    if (op.weights[i] == -128) {  // no message built per weight: 10^5 of them load in ~1 ms
      refuse(ErrorCode::kFieldOutOfRange, w,
             "weights[" + num(static_cast<std::int64_t>(i)) + "] is -128 (must be in [-127, 127])");
    }
  }
  r.padding("weights");
  op.bias = read_i32s(r, oc, "bias");
  op.multiplier = read_i32s(r, oc, "multiplier");
  op.shift = read_i32s(r, oc, "shift");
  for (std::size_t c = 0; c < oc; ++c) {
    check_quant(op.multiplier[c], op.shift[c], w, "channel " + num(static_cast<std::int64_t>(c)));
  }
  if (p.activation == Activation::kLeakyRelu) {
    op.neg_multiplier = read_i32s(r, oc, "neg_multiplier");
    op.neg_shift = read_i32s(r, oc, "neg_shift");
    for (std::size_t c = 0; c < oc; ++c) {
      check_quant(op.neg_multiplier[c], op.neg_shift[c], w,
                  "channel " + num(static_cast<std::int64_t>(c)) + " negative");
    }
  } else {
    op.neg_multiplier = op.multiplier;
    op.neg_shift = op.shift;
  }
  return op;
}

AddOp read_add(Reader& r, std::uint32_t payload, const std::vector<TensorInfo>& tensors, Graph& g) {
  const std::string& w = r.where();
  check(payload == 60, ErrorCode::kBadSection, w, "payload_size " + num(payload) + " != 60");
  AddOp op;
  op.in1_tensor = r.u32("in1_tensor");
  op.in2_tensor = r.u32("in2_tensor");
  op.out_tensor = r.u32("out_tensor");
  const TensorInfo& t1 = g.use(op.in1_tensor, tensors, w, "in1_tensor");
  const TensorInfo& t2 = g.use(op.in2_tensor, tensors, w, "in2_tensor");
  const TensorInfo& tout = g.produce(op.out_tensor, tensors, w);
  check(t1.channels == t2.channels && t2.channels == tout.channels, ErrorCode::kFieldOutOfRange, w,
        "channel counts differ (" + num(t1.channels) + ", " + num(t2.channels) + ", " +
            num(tout.channels) + ")");
  const std::uint8_t act = r.u8("activation");
  r.reserved_zero(3, "reserved bytes after activation");
  auto& p = op.params;
  p.act_min = r.i32("act_min");
  p.act_max = r.i32("act_max");
  op.leaky_alpha = r.f32("leaky_alpha");
  p.m1 = r.i32("m1");
  p.s1 = r.i32("s1");
  p.m2 = r.i32("m2");
  p.s2 = r.i32("s2");
  p.out.multiplier = r.i32("m_out");
  p.out.shift = r.i32("s_out");
  const std::int32_t neg_m = r.i32("neg_m_out");
  const std::int32_t neg_s = r.i32("neg_s_out");
  p.zp1 = t1.zero_point;
  p.zp2 = t2.zero_point;
  p.out_zp = tout.zero_point;
  const Activation a = check_activation(act, p.act_min, p.act_max, op.leaky_alpha, p.out_zp, w);
  check_quant(p.m1, p.s1, w, "m1/s1");
  check_quant(p.m2, p.s2, w, "m2/s2");
  check_quant(p.out.multiplier, p.out.shift, w, "m_out/s_out");
  if (a == Activation::kLeakyRelu) {
    check_quant(neg_m, neg_s, w, "neg_m_out/neg_s_out");
    p.out.neg_multiplier = neg_m;
    p.out.neg_shift = neg_s;
  } else {
    check(neg_m == 0 && neg_s == 0, ErrorCode::kFieldOutOfRange, w,
          "neg_m_out/neg_s_out must be 0 unless LEAKY_RELU");
    p.out.neg_multiplier = p.out.multiplier;
    p.out.neg_shift = p.out.shift;
  }
  return op;
}

// Version 2's DEPTH_TO_SPACE: block 2 … 8, in channels = out channels · block², and the output
// keeps the input's quantization (the values are copied).
DepthToSpaceOp read_depth_to_space(Reader& r, std::uint32_t payload,
                                   const std::vector<TensorInfo>& tensors, Graph& g) {
  const std::string& w = r.where();
  check(payload == 12, ErrorCode::kBadSection, w, "payload_size " + num(payload) + " != 12");
  DepthToSpaceOp op;
  op.in_tensor = r.u32("in_tensor");
  op.out_tensor = r.u32("out_tensor");
  const TensorInfo& tin = g.use(op.in_tensor, tensors, w, "in_tensor");
  const TensorInfo& tout = g.produce(op.out_tensor, tensors, w);
  const std::uint8_t block = r.u8("block");
  r.reserved_zero(3, "reserved bytes after block");
  check_range(block, 2, kernels::kMaxDepthToSpaceBlock, w, "block");
  const std::uint32_t b2 = std::uint32_t{block} * block;
  check(tin.channels % b2 == 0, ErrorCode::kFieldOutOfRange, w,
        "in channels " + num(tin.channels) + " not a multiple of block² = " + num(b2));
  check(tout.channels * b2 == tin.channels, ErrorCode::kFieldOutOfRange, w,
        "out channels " + num(tout.channels) +
            " != in channels / block² = " + num(tin.channels / b2));
  check(tout.zero_point == tin.zero_point && tout.scale == tin.scale, ErrorCode::kFieldOutOfRange,
        w, "output zero point and scale must equal the input's");
  op.params.block = block;
  op.params.out_ch = static_cast<std::int32_t>(tout.channels);
  return op;
}

// The header's counts that shape the rest of the file.
struct Counts {
  std::uint32_t total = 0;  // total_size, checked equal to the file length
  std::uint32_t ops = 0, tensors = 0, latent_channels = 0;
};

// Bytes [0, 48): magic, version, sizes, CRC32C and model id (checked over the whole file), then
// the model's own fields into `m`.
Counts read_header(std::span<const std::uint8_t> data, ModelFile& m) {
  check(data.size() >= kHeaderSize, ErrorCode::kTruncated, "header",
        "file of " + num(static_cast<std::int64_t>(data.size())) + " bytes is shorter than 48");
  Reader h(data, 0, kHeaderSize, "header");
  static constexpr std::uint8_t kMagic[8] = {'E', 'G', 'M', 'O', 'D', 'E', 'L', 0};
  check(std::memcmp(h.take(8, "magic").data(), kMagic, 8) == 0, ErrorCode::kBadMagic, "header",
        "magic is not \"EGMODEL\\0\"");
  const std::uint32_t version = h.u32("format_version");
  check(version == kFormatVersion || version == kFormatVersion2, ErrorCode::kBadVersion, "header",
        "format_version " + num(version) + " unsupported (this loader reads 1 and 2)");
  m.format_version = version;
  const std::uint32_t header_size = h.u32("header_size");
  check(header_size == kHeaderSize, ErrorCode::kBadHeaderSize, "header",
        "header_size " + num(header_size) + " != 48");
  Counts n;
  n.total = h.u32("total_size");
  check(n.total == data.size(), ErrorCode::kSizeMismatch, "header",
        "total_size " + num(n.total) + " != file length " +
            num(static_cast<std::int64_t>(data.size())));
  check(n.total % 4 == 0 && n.total > kHeaderSize && n.total <= kMaxTotalSize,
        ErrorCode::kSizeMismatch, "header",
        "total_size " + num(n.total) + " not a multiple of 4 in (48, 16777216]");
  const std::uint32_t crc = h.u32("crc32c");
  check(protocol::crc32c(data.subspan(24)) == crc, ErrorCode::kCrcMismatch, "header",
        "crc32c mismatch (corrupted file)");
  const auto id = h.take(8, "model_id");
  std::memcpy(m.model_id.data(), id.data(), 8);
#if EDGEGRASP_INT8_HAVE_OPENSSL
  std::uint8_t digest[SHA256_DIGEST_LENGTH];
  SHA256(data.data() + 32, data.size() - 32, digest);
  check(std::memcmp(digest, m.model_id.data(), 8) == 0, ErrorCode::kModelIdMismatch, "header",
        "model_id is not the SHA-256 prefix of bytes [32, total_size)");
#endif
  m.nominal_h = h.u16("nominal_h");
  m.nominal_w = h.u16("nominal_w");
  m.in_channels = h.u16("in_channels");
  m.downsample = h.u16("downsample");
  const std::uint8_t pad_rule = h.u8("pad_rule");
  n.ops = h.u8("op_count");
  n.tensors = h.u16("tensor_count");
  n.latent_channels = h.u16("latent_channels");
  const std::uint16_t input_kind = h.u16("input_kind");
  check_range(m.nominal_h, 1, 4096, "header", "nominal_h");
  check_range(m.nominal_w, 1, 4096, "header", "nominal_w");
  if (version == kFormatVersion) {
    check(input_kind == 0, ErrorCode::kNonZeroPadding, "header", "reserved field not 0");
  }
  check_range(input_kind, 0, 1, "header", "input_kind");
  m.input_kind = static_cast<InputKind>(input_kind);
  if (m.input_kind == InputKind::kRgbImage) {
    check_range(m.in_channels, 3, 3, "header", "in_channels");
  } else {
    check_range(m.in_channels, 1, kMaxChannels, "header", "in_channels");
  }
  check_range(m.downsample, 1, 64, "header", "downsample");
  check_range(pad_rule, 0, 1, "header", "pad_rule");
  m.pad_rule = static_cast<PadRule>(pad_rule);
  check(m.input_kind == InputKind::kRgbImage || m.pad_rule == PadRule::kNone,
        ErrorCode::kFieldOutOfRange, "header", "input_kind 1 (int8 tensor) needs pad_rule 1");
  check_range(n.ops, 1, kMaxOps, "header", "op_count");
  check_range(n.tensors, 2, kMaxTensors, "header", "tensor_count");
  check_range(n.latent_channels, 1, kMaxChannels, "header", "latent_channels");
  return n;
}

// The sections in file order, each starting where the previous one ends.
class Sections {
 public:
  struct Section {
    Reader payload;  // named "section i (TAG)"
    std::uint32_t size;
    std::string tag;
  };

  Sections(std::span<const std::uint8_t> data, std::uint32_t total) : data_(data), total_(total) {}

  // Opens section `index`, whose tag must be one of `tags`.
  Section next(std::initializer_list<const char*> tags, std::size_t index) {
    const std::string where = "section " + num(static_cast<std::int64_t>(index));
    check(total_ - pos_ >= 8, ErrorCode::kTruncated, where, "missing");
    Reader s(data_, pos_, pos_ + 8, where);
    const auto tag_bytes = s.take(4, "tag");
    const std::uint32_t size = s.u32("payload_size");
    std::string tag(tag_bytes.begin(), tag_bytes.end());
    bool known = false;
    for (const char* t : tags) known = known || tag == t;
    check(known, ErrorCode::kBadSection, where, "unexpected tag '" + tag + "'");
    check(size % 4 == 0 && size <= total_ - pos_ - 8, ErrorCode::kBadSection, where,
          "payload_size " + num(size) + " invalid");
    const std::size_t start = pos_ + 8;
    pos_ = start + size;
    return {Reader(data_, start, start + size, where + " (" + tag + ")"), size, std::move(tag)};
  }

  // Where the next section would start (the file's end once the last one is read).
  std::size_t pos() const { return pos_; }
  std::span<const std::uint8_t> data() const { return data_; }

 private:
  std::span<const std::uint8_t> data_;
  std::uint32_t total_;
  std::size_t pos_ = kHeaderSize;
};

// Section 0, TNSR: one 16-byte record per tensor; tensor 0 is the RGB input.
void read_tensor_table(Sections& sections, std::uint32_t tensor_count, ModelFile& m) {
  auto [tr, tsize, tag] = sections.next({"TNSR"}, 0);
  check(tsize == 16u * tensor_count, ErrorCode::kBadSection, tr.where(),
        "payload_size " + num(tsize) + " != 16 * tensor_count");
  m.tensors.resize(tensor_count);
  for (std::uint32_t t = 0; t < tensor_count; ++t) {
    const std::string w = "tensor " + num(t);
    TensorInfo& ti = m.tensors[t];
    ti.channels = tr.u32("channels");
    ti.zero_point = tr.i32("zero_point");
    ti.scale = tr.f32("scale");
    const std::uint32_t res = tr.u32("reserved");
    check_range(ti.channels, 1, kMaxChannels, w, "channels");
    check_range(ti.zero_point, -128, 127, w, "zero_point");
    check(std::isfinite(ti.scale) && ti.scale > 0.0f, ErrorCode::kFieldOutOfRange, w,
          "scale is not finite and > 0");
    check(res == 0, ErrorCode::kNonZeroPadding, w, "reserved not 0");
  }
  if (m.input_kind == InputKind::kRgbImage) {
    check(m.tensors[0].channels == m.in_channels && m.tensors[0].zero_point == -128 &&
              m.tensors[0].scale == static_cast<float>(1.0 / 255.0),
          ErrorCode::kFieldOutOfRange, "tensor 0",
          "input tensor must be 3 channels, zero point -128, scale 1/255");
  } else {
    check(m.tensors[0].channels == m.in_channels, ErrorCode::kFieldOutOfRange, "tensor 0",
          "channels " + num(m.tensors[0].channels) + " != in_channels " + num(m.in_channels));
  }
}

// Sections 1..op_count, CONV or ADD (version 2 also D2S), in execution order; returns which
// tensors were written/read.
Graph read_ops(Sections& sections, std::uint32_t op_count, ModelFile& m) {
  Graph g;
  g.count = static_cast<std::uint32_t>(m.tensors.size());
  g.written.assign(g.count, false);
  g.read.assign(g.count, false);
  g.written[0] = true;
  for (std::uint32_t i = 0; i < op_count; ++i) {
    auto [r, size, tag] = m.format_version == kFormatVersion2
                              ? sections.next({"CONV", "ADD ", "D2S "}, 1 + i)
                              : sections.next({"CONV", "ADD "}, 1 + i);
    const std::string name = tag == "CONV" ? " (CONV)" : tag == "ADD " ? " (ADD)" : " (D2S)";
    Reader named(sections.data(), r.pos(), r.pos() + size, "op " + num(i) + name);
    if (tag == "CONV") {
      m.ops.emplace_back(read_conv(named, size, m.tensors, g));
    } else if (tag == "D2S ") {
      m.ops.emplace_back(read_depth_to_space(named, size, m.tensors, g));
    } else {
      m.ops.emplace_back(read_add(named, size, m.tensors, g));
    }
    check(named.left() == 0, ErrorCode::kBadSection, named.where(),
          num(static_cast<std::int64_t>(named.left())) + " bytes left in the section");
  }
  return g;
}

// The graph as a whole: the last op makes the latent; every tensor is written and read.
void check_graph(const ModelFile& m, const Graph& g, std::uint32_t latent_channels) {
  const auto* last = std::get_if<ConvOp>(&m.ops.back());
  check(last != nullptr && last->params.activation == Activation::kNone &&
            last->params.act_min == -128 && last->params.act_max == 127,
        ErrorCode::kBadGraph, "last op", "must be a CONV, activation NONE, clamp [-128, 127]");
  check(m.tensors[last->out_tensor].zero_point == 0, ErrorCode::kBadGraph, "last op",
        "latent zero point must be 0");
  check(m.tensors[last->out_tensor].channels == latent_channels, ErrorCode::kFieldOutOfRange,
        "header", "latent_channels " + num(latent_channels) + " != last op's out channels");
  for (std::uint32_t t = 0; t < g.count; ++t) {
    check(g.written[t], ErrorCode::kBadGraph, "tensor table",
          "tensor " + num(t) + " never written");
    check(g.read[t] || t == last->out_tensor, ErrorCode::kBadGraph, "tensor table",
          "tensor " + num(t) + " written but never read");
  }
}

// The last section, ENTR: one frequency table per latent channel; nothing may follow it.
void read_entropy_tables(Sections& sections, std::uint32_t op_count, std::uint32_t latent_channels,
                         std::uint32_t total, ModelFile& m) {
  auto [er, esize, tag] = sections.next({"ENTR"}, 1u + op_count);
  (void)esize;
  std::vector<std::vector<std::uint16_t>> freqs(latent_channels);
  std::vector<entropy::ChannelTableView> views(latent_channels);
  for (std::uint32_t c = 0; c < latent_channels; ++c) {
    const std::string w = "entropy table " + num(c);
    const std::int32_t min_c = er.i32("min_c");
    const std::uint32_t n_c = er.u32("n_c");
    check_range(min_c, -128, 127, w, "min_c");
    check_range(n_c, 1, 128 - min_c, w, "n_c");
    freqs[c].resize(n_c + 1);
    std::uint32_t sum = 0;
    for (std::uint32_t i = 0; i <= n_c; ++i) {
      freqs[c][i] = er.u16("freq");
      if (freqs[c][i] == 0) refuse(ErrorCode::kFieldOutOfRange, w, "freq[" + num(i) + "] is 0");
      sum += freqs[c][i];  // ≤ 257 · 65 535
    }
    check(sum == entropy::kTotalFrequency, ErrorCode::kFieldOutOfRange, w,
          "frequencies sum to " + num(sum) + ", not 65536");
    er.padding("freq");
    views[c] = {min_c, freqs[c]};
  }
  check(er.left() == 0, ErrorCode::kTrailingBytes, "ENTR", "bytes left after the last table");
  check(sections.pos() == total, ErrorCode::kTrailingBytes, "file",
        num(static_cast<std::int64_t>(total - sections.pos())) + " bytes after the last section");
  const entropy::TableStatus st = m.tables.assign(views);
  check(st.error == entropy::Error::kOk, ErrorCode::kFieldOutOfRange,
        "entropy table " + num(static_cast<std::int64_t>(st.channel)),
        std::string(entropy::to_string(st.error)));
}

// The whole file, in file order; the first rule broken is thrown as an Error.
ModelFile parse(std::span<const std::uint8_t> data) {
  ModelFile m;
  const Counts n = read_header(data, m);
  Sections sections(data, n.total);
  read_tensor_table(sections, n.tensors, m);
  const Graph g = read_ops(sections, n.ops, m);
  check_graph(m, g, n.latent_channels);
  read_entropy_tables(sections, n.ops, n.latent_channels, n.total, m);
  const bool uses_v2 = m.input_kind != InputKind::kRgbImage ||
                       std::any_of(m.ops.begin(), m.ops.end(), [](const Op& op) {
                         return std::holds_alternative<DepthToSpaceOp>(op);
                       });
  check(uses_v2 == (m.format_version == kFormatVersion2), ErrorCode::kBadVersion, "header",
        "format_version " + num(m.format_version) + " but the file " +
            (uses_v2 ? "needs" : "does not need") + " version 2");
  return m;
}

}  // namespace

bool verifies_model_id() noexcept {
  return EDGEGRASP_INT8_HAVE_OPENSSL != 0;
}

Result<ModelFile> load_model_file(const std::string& path) {
  const auto unreadable = [&path](const char* why) {
    return Error{ErrorCode::kUnreadable, path, why};
  };
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) return unreadable("cannot be opened");
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in),
                                        std::istreambuf_iterator<char>()};
  if (in.bad()) return unreadable("cannot be read");
  return load_model(bytes);
}

Result<ModelFile> load_model(std::span<const std::uint8_t> bytes) {
  try {
    return parse(bytes);
  } catch (Error& refusal) {
    return std::move(refusal);
  }
}

}  // namespace edgegrasp::int8::model
