#include "edgegrasp/edge_fw/offload/decision_json.hpp"

#include <charconv>
#include <cmath>
#include <string_view>

namespace edgegrasp::edge_fw::offload {
namespace {

// Appends into a span and counts what did not fit, like snprintf.
class Writer {
 public:
  explicit Writer(std::span<char> out) : out_(out) {}

  std::size_t length() const { return length_; }

  void raw(std::string_view s) {
    for (const char c : s) put(c);
  }

  void string(std::string_view s) {
    static constexpr char kHex[] = "0123456789abcdef";
    put('"');
    for (const char c : s) {
      const auto u = static_cast<unsigned char>(c);
      switch (c) {
        case '"':
          raw("\\\"");
          break;
        case '\\':
          raw("\\\\");
          break;
        case '\n':
          raw("\\n");
          break;
        case '\r':
          raw("\\r");
          break;
        case '\t':
          raw("\\t");
          break;
        default:
          if (u < 0x20) {
            raw("\\u00");
            put(kHex[u >> 4]);
            put(kHex[u & 0xF]);
          } else {
            put(c);  // UTF-8 passes through
          }
      }
    }
    put('"');
  }

  void number(double v, int decimals) {
    if (!std::isfinite(v)) {
      raw("null");
      return;
    }
    if (v == 0) v = 0;  // no "-0.000"
    char buffer[64];
    // Beyond 1e15 fixed notation would grow without bound: scientific keeps every number short.
    const auto r =
        std::fabs(v) < 1e15
            ? std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::fixed, decimals)
            : std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::scientific, 6);
    if (r.ec != std::errc{}) {
      raw("null");
      return;
    }
    raw({buffer, static_cast<std::size_t>(r.ptr - buffer)});
  }

  void integer(std::uint64_t v) {
    char buffer[24];
    const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
    raw({buffer, static_cast<std::size_t>(r.ptr - buffer)});
  }

  void boolean(bool v) { raw(v ? "true" : "false"); }

  /// `"key":` preceded by a comma unless first.
  void key(std::string_view k, bool first = false) {
    if (!first) put(',');
    string(k);
    put(':');
  }

 private:
  void put(char c) {
    if (length_ < out_.size()) out_[length_] = c;
    ++length_;
  }

  std::span<char> out_;
  std::size_t length_ = 0;
};

constexpr double kMs = 1e3;

void write_option(Writer& w, const OptionEstimate& e) {
  w.raw("{");
  w.key("name", true);
  w.string(e.name);
  w.key("scheme");
  w.string(to_string(e.scheme));
  w.key("eligible");
  w.boolean(e.eligible);
  w.key("accuracy");
  w.number(e.accuracy, 4);
  w.key("bytes");
  w.number(e.bytes, 0);
  w.key("edge_ms");
  w.number(e.edge_compute_s * kMs, 3);
  w.key("server_ms");
  w.number(e.server_compute_s * kMs, 3);
  w.key("predicted_ms");
  w.number(e.predicted_s * kMs, 3);
  w.key("transfer_ms");
  w.number(e.transfer_s * kMs, 3);
  w.raw("}");
}

}  // namespace

std::size_t write_decision_json(const Decision& d, std::span<char> out) {
  Writer w(out);
  const bool chosen_valid = d.option < d.option_count;
  w.raw("{");
  w.key("seq", true);
  w.integer(d.seq);
  w.key("option");
  w.integer(d.option);
  w.key("name");
  w.string(chosen_valid ? d.options[d.option].name : std::string_view{});
  w.key("scheme");
  w.string(chosen_valid ? to_string(d.options[d.option].scheme) : std::string_view{});
  w.key("current");
  w.integer(d.current);
  w.key("reason");
  w.string(to_string(d.reason));
  w.key("probe");
  w.boolean(d.probe);
  w.key("link_up");
  w.boolean(d.link_up);
  w.key("throughput_Bps");
  w.number(d.throughput_bytes_per_s, 0);
  w.key("throughput_source");
  w.string(to_string(d.throughput_source));
  w.key("rtt_ms");
  w.number(d.rtt_s * kMs, 3);
  w.key("model");
  w.raw("{");
  w.key("fitted", true);
  w.boolean(d.model_fitted);
  w.key("overhead_ms");
  w.number(d.theta[0] * kMs, 3);
  w.key("transfer");
  w.number(d.theta[1], 4);
  w.key("rtt");
  w.number(d.theta[2], 4);
  w.key("edge");
  w.number(d.theta[3], 4);
  w.key("server");
  w.number(d.theta[4], 4);
  w.raw("}");
  w.key("options");
  w.raw("[");
  for (std::size_t i = 0; i < d.option_count && i < kMaxOptions; ++i) {
    if (i > 0) w.raw(",");
    write_option(w, d.options[i]);
  }
  w.raw("]}");
  return w.length();
}

std::string decision_json(const Decision& decision) {
  std::string s(kDecisionJsonMaxBytes, '\0');
  std::size_t n = write_decision_json(decision, s);
  if (n > s.size()) {
    s.resize(n);
    n = write_decision_json(decision, s);
  }
  s.resize(n);
  return s;
}

}  // namespace edgegrasp::edge_fw::offload
