#include "edgegrasp/edge_fw/offload/decision_json.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

#include "json_check.hpp"
#include "link_sim.hpp"

namespace edgegrasp::edge_fw::offload {
namespace {

Decision one_option_decision() {
  Decision d;
  d.seq = 7;
  d.reason = Reason::kHold;
  d.throughput_bytes_per_s = 125000.4;
  d.throughput_source = ThroughputSource::kWrite;
  d.rtt_s = 0.0105;
  d.theta = {0.0015, 1.0, 1.25, 1.0, 0.9999};
  d.model_fitted = true;
  d.option_count = 1;
  d.options[0] =
      OptionEstimate{"latent2", Scheme::kLatent, true, 0.93, 1200.4, 0.037, 0.025, 0.0816};
  return d;
}

TEST(DecisionJson, OneOptionDecision_MatchesTheExactString) {
  EXPECT_EQ(decision_json(one_option_decision()),
            R"({"seq":7,"option":0,"name":"latent2","scheme":"LATENT","current":0,)"
            R"("reason":"hold","probe":false,"link_up":true,"throughput_Bps":125000,)"
            R"("throughput_source":"write","rtt_ms":10.500,"model":{"fitted":true,)"
            R"("overhead_ms":1.500,"transfer":1.0000,"rtt":1.2500,"edge":1.0000,)"
            R"("server":0.9999},"options":[{"name":"latent2","scheme":"LATENT",)"
            R"("eligible":true,"accuracy":0.9300,"bytes":1200,"edge_ms":37.000,)"
            R"("server_ms":25.000,"predicted_ms":81.600,"transfer_ms":0.000}]})");
}

TEST(DecisionJson, Names_AreEscaped) {
  Decision d = one_option_decision();
  const std::string name = std::string("a\"b\\c\nd\te\x01") + "\xc3\xa9";  // é in UTF-8
  d.options[0].name = name;
  const std::string json = decision_json(d);
  EXPECT_NE(json.find(R"("name":"a\"b\\c\nd\te\u0001)"
                      "\xc3\xa9"
                      R"(")"),
            std::string::npos)
      << json;
  test::JsonCheck check;
  EXPECT_TRUE(check.valid(json)) << json;
}

TEST(DecisionJson, NonFiniteNumbers_AreNull) {
  Decision d = one_option_decision();
  d.rtt_s = NAN;
  d.options[0].predicted_s = INFINITY;
  const std::string json = decision_json(d);
  EXPECT_NE(json.find(R"("rtt_ms":null)"), std::string::npos);
  EXPECT_NE(json.find(R"("predicted_ms":null)"), std::string::npos);
  EXPECT_TRUE(test::JsonCheck().valid(json)) << json;
}

// Given a selector driven through 10 s of the rate-change simulation, then every decision's JSON
// is valid, has the documented top-level keys in order, and fits kDecisionJsonMaxBytes.
TEST(DecisionJson, EverySimulatedDecision_IsValidJson) {
  const auto options = test::offload_options();
  const auto specs = test::specs(options);
  auto selector = Selector::create({}, specs, test::kOriginalAccuracy);
  ASSERT_TRUE(selector);
  test::JsonCheck check;
  const std::vector<std::string> keys{
      "seq",    "option", "name",    "scheme",         "current",
      "reason", "probe",  "link_up", "throughput_Bps", "throughput_source",
      "rtt_ms", "model",  "options"};
  int checked = 0;
  for (double t = 0; t < 10; t += 1 / 30.0) {
    const Decision d = selector->decide(test::at(t));
    std::array<char, kDecisionJsonMaxBytes> buffer{};
    const std::size_t n = write_decision_json(d, buffer);
    ASSERT_LE(n, buffer.size());
    const std::string_view json(buffer.data(), n);
    ASSERT_TRUE(check.valid(json)) << json;
    ASSERT_EQ(check.top_level_keys(), keys);
    FrameResult r;
    r.bytes_sent = static_cast<std::size_t>(options[d.option].bytes);
    r.edge_compute = test::dur(options[d.option].edge_s);
    r.latency = test::dur(0.1);
    selector->on_frame_result(test::at(t + 0.02), d, r);
    ++checked;
  }
  EXPECT_GT(checked, 290);
}

// Given 16 options with 32-byte names that all need \u escapes and every number near its largest,
// then the JSON still fits kDecisionJsonMaxBytes.
TEST(DecisionJson, WorstCaseDecision_FitsTheMaxBytes) {
  const std::string name(kMaxNameBytes, '\x01');
  Decision d;
  d.seq = UINT64_MAX;
  d.option = kMaxOptions - 1;
  d.current = kMaxOptions - 1;
  d.reason = Reason::kSwitchIneligible;
  d.throughput_bytes_per_s = -9.99e14;
  d.throughput_source = ThroughputSource::kDeliveryLowerBound;
  d.rtt_s = -9.99e11;
  d.theta = {-9.99e11, -9.99e14, -9.99e14, -9.99e14, -9.99e14};
  d.option_count = kMaxOptions;
  for (auto& o : d.options) {
    o = OptionEstimate{name,     Scheme::kLatent, false,    -9.99e14,
                       -9.99e14, -9.99e11,        -9.99e11, -1e300};
  }
  const std::size_t n = write_decision_json(d, std::span<char>{});
  EXPECT_LE(n, kDecisionJsonMaxBytes);
  EXPECT_TRUE(test::JsonCheck().valid(decision_json(d)));
}

TEST(DecisionJson, SmallBuffer_ReturnsTheFullLengthAndAPrefix) {
  const Decision d = one_option_decision();
  const std::string full = decision_json(d);
  std::array<char, 16> small{};
  EXPECT_EQ(write_decision_json(d, small), full.size());
  EXPECT_EQ(std::string_view(small.data(), small.size()), full.substr(0, small.size()));
}

}  // namespace
}  // namespace edgegrasp::edge_fw::offload
