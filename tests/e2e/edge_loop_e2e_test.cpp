// The robot loop end to end: the real edgegrasp-edge process (synthetic camera, AUTO scheme, the
// in-process CANopen gripper emulator on the in-memory bus) against the real edgegrasp-server with
// TLS 1.3 and the shipped models. The edge's JSON log lines are the observable behaviour.
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "server_process.hpp"

namespace fs = std::filesystem;
using edgegrasp::test::ServerProcess;
using edgegrasp::test::work_dir;
using json = nlohmann::json;
using namespace std::chrono_literals;

namespace {

const std::string kSrc = EDGEGRASP_SOURCE_DIR;

// The edge as a child process; its JSON log goes to a file, stderr to another.
class EdgeProcess {
 public:
  EdgeProcess(std::uint16_t port, const std::string& name, std::vector<std::string> extra,
              const std::string& device = "robot-1") {
    const auto& pki = edgegrasp::test_support::test_pki_dir();
    log_ = work_dir() / (name + ".jsonl");
    err_ = work_dir() / (name + ".err");
    std::vector<std::string> args = {EDGEGRASP_EDGE_BIN,
                                     "--port",
                                     std::to_string(port),
                                     "--ca",
                                     pki + "/ca.crt",
                                     "--cert",
                                     pki + "/devices/" + device + ".crt",
                                     "--key",
                                     pki + "/devices/" + device + ".key",
                                     "--device",
                                     device,
                                     "--models",
                                     kSrc + "/models/codec",
                                     "--calibration",
                                     kSrc + "/edge_fw/app/config/sim_camera.json",
                                     "--accuracy-table",
                                     kSrc + "/models/codec/grasp_accuracy/results.json",
                                     "--log",
                                     log_.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    pid_ = edgegrasp::test::spawn(std::move(args), "/dev/null", err_);
  }
  ~EdgeProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  // The exit status, or -1 if it did not exit within `limit`.
  int wait(std::chrono::seconds limit) { return edgegrasp::test::wait_exit(pid_, limit); }
  void signal(int sig) const { ::kill(pid_, sig); }
  std::vector<json> lines() const {
    std::ifstream in(log_);
    std::vector<json> out;
    for (std::string line; std::getline(in, line);) {
      if (!line.empty()) out.push_back(json::parse(line));
    }
    return out;
  }
  std::string stderr_text() const {
    std::ifstream in(err_);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  // Waits until `pred` holds for the log lines so far; false at once if the edge exited.
  template <class Pred>
  bool wait_for(Pred pred, std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      if (pid_ > 0 && edgegrasp::test::wait_exit(pid_, 0ms) >= 0) return pred(lines());
      try {
        if (pred(lines())) return true;
      } catch (const json::parse_error&) {
        // a line being written
      }
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }

 private:
  pid_t pid_ = -1;
  fs::path log_, err_;
};

std::vector<json> events(const std::vector<json>& lines, const std::string& kind) {
  std::vector<json> out;
  for (const auto& l : lines) {
    if (l.at("event") == kind) out.push_back(l);
  }
  return out;
}

// A loopback port nothing listens on (bound, read back, closed).
std::uint16_t closed_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    throw std::runtime_error("closed_port: no socket");
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

}  // namespace

// Given no server at all, when the edge runs AUTO, then every connection attempt is logged as
// failed with its reason and back-off, AUTO runs each frame on the device (LOCAL: no bytes sent),
// grasps are executed on the gripper, and the edge exits 0.
TEST(EdgeLoopE2E, NoServer_AutoRunsLocalAndLogsConnectFailures) {
  EdgeProcess edge(closed_port(), "local",
                   {"--scheme", "auto", "--frames", "10", "--objects", "1-3", "--fps", "4",
                    "--detector-dir", kSrc + "/models/detector", "--max-age-ms", "60000"});
  ASSERT_EQ(edge.wait(120s), 0) << edge.stderr_text();
  const auto lines = edge.lines();
  const auto failed = events(lines, "connect_failed");
  ASSERT_GE(failed.size(), 1U) << "a robot that cannot reach its server says so";
  EXPECT_EQ(failed[0].at("attempt").get<int>(), 1);
  EXPECT_GT(failed[0].at("retry_in_ms").get<int>(), 0);
  EXPECT_NE(failed[0].at("why").get<std::string>().find("refused"), std::string::npos)
      << failed[0].dump();
  const auto frames = events(lines, "frame");
  ASSERT_EQ(frames.size(), 10U);
  int executed = 0;
  for (const auto& f : frames) {
    EXPECT_EQ(f.at("scheme"), "LOCAL") << f.dump();
    EXPECT_EQ(f.at("wire_bytes").get<int>(), 0) << f.dump();
    EXPECT_FALSE(f.at("decision").at("link_up").get<bool>()) << f.dump();
    if (f.at("outcome") == "executed") ++executed;
  }
  EXPECT_GE(executed, 5);
  const auto summary = events(lines, "summary");
  ASSERT_EQ(summary.size(), 1U);
  EXPECT_EQ(summary[0].at("local").get<int>(), 10);
  EXPECT_EQ(summary[0].at("connects").get<int>(), 0);
}

// Given the server and the edge with AUTO, when the edge runs 12 frames of synthetic scenes, then
// every frame is answered, grasps are executed on the CANopen gripper with openings inside its
// range, every frame line carries the decision's inputs, and the edge exits 0 after BYE.
TEST(EdgeLoopE2E, Auto_FramesAnsweredAndGraspsExecuted) {
  ServerProcess server({}, {1});
  EdgeProcess edge(server.port(), "auto",
                   {"--scheme", "auto", "--point", "1", "--frames", "12", "--objects", "1-3",
                    // The sanitizer build's server takes seconds a frame on 2 busy cores: the
                    // test checks behaviour, not speed.
                    "--max-age-ms", "60000", "--answer-timeout-ms", "120000"});
  ASSERT_EQ(edge.wait(240s), 0) << edge.stderr_text();
  const auto lines = edge.lines();
  const auto frames = events(lines, "frame");
  ASSERT_EQ(frames.size(), 12u) << edge.stderr_text();
  int executed = 0;
  for (const auto& f : frames) {
    EXPECT_TRUE(f.contains("seq")) << f.dump();  // answered
    ASSERT_TRUE(f.contains("decision")) << f.dump();
    EXPECT_TRUE(f.at("decision").contains("options")) << f.dump();
    // LOCAL (the first frames while TLS connects, and AUTO's probes) sends nothing.
    if (f.at("scheme") == "LOCAL") {
      EXPECT_EQ(f.at("wire_bytes").get<int>(), 0) << f.dump();
    } else {
      EXPECT_GT(f.at("bytes").get<int>(), 0) << f.dump();
    }
    if (f.at("outcome") == "executed") {
      ++executed;
      const double mm = f.at("grasp").at("opening_mm").get<double>();
      EXPECT_GE(mm, 0.0);
      EXPECT_LE(mm, 85.0 - 10.0);  // the gripper's stroke less both clearances
    } else {
      // Not executed: refused by the selector (with the reason), or decided but refused by the
      // gripper driver (never silently).
      EXPECT_TRUE(f.contains("refusal") ||
                  f.at("outcome").get<std::string>().rfind("gripper", 0) == 0)
          << f.dump();
    }
  }
  EXPECT_GE(executed, 6) << "most synthetic scenes have a graspable object in range";
  const auto summary = events(lines, "summary");
  ASSERT_EQ(summary.size(), 1u);
  EXPECT_EQ(summary[0].at("answered").get<int>(), 12);
  EXPECT_EQ(summary[0].at("executed").get<int>(), executed);
  EXPECT_EQ(events(lines, "gripper").size(), 1u);
  // LOCAL can always run the next frame at once; the loop must still hear the link come up.
  EXPECT_EQ(events(lines, "connected").size(), 1u);
  EXPECT_EQ(summary[0].at("connects").get<int>(), 1);
}

// Given a running loop, when the server is killed and a new one starts on the same port, then
// the edge stops acting (its frames are lost, not executed), reconnects by itself and executes
// grasps again; SIGTERM then ends it with exit 0.
TEST(EdgeLoopE2E, ServerKilled_EdgeReconnectsAndResumes) {
  auto server = std::make_unique<ServerProcess>(std::vector<std::string>{}, std::vector<int>{1});
  const auto port = server->port();
  EdgeProcess edge(port, "reconnect",
                   {"--scheme", "latent", "--point", "1", "--fps", "10", "--objects", "1-3",
                    "--max-age-ms", "60000", "--answer-timeout-ms", "120000"});
  ASSERT_TRUE(edge.wait_for([](const auto& l) { return events(l, "frame").size() >= 3; }, 180s))
      << edge.stderr_text();
  server.reset();  // SIGKILL
  ASSERT_TRUE(edge.wait_for([](const auto& l) { return !events(l, "disconnected").empty(); }, 30s));
  ServerProcess again({}, {1}, port);
  ASSERT_TRUE(edge.wait_for(
      [](const auto& l) {
        int after = 0;
        bool reconnected = false;
        for (const auto& e : l) {
          if (e.at("event") == "connected" && e.at("epoch").template get<int>() >= 2) {
            reconnected = true;
          }
          if (reconnected && e.at("event") == "frame" && e.contains("seq")) ++after;
        }
        return after >= 3;
      },
      180s))
      << edge.stderr_text();
  edge.signal(SIGTERM);
  EXPECT_EQ(edge.wait(30s), 0) << edge.stderr_text();
  const auto lines = edge.lines();
  const auto summary = events(lines, "summary");
  ASSERT_EQ(summary.size(), 1u);
  EXPECT_EQ(summary[0].at("signal"), true);
  EXPECT_GE(summary[0].at("connects").get<int>(), 2);
}

// Given one server holding codec point 1 (v1) and a v2 bundle (tests/data/codec_v2/bundle.egc,
// paired with point 1's decoder graph: C = 64 and f = 8 match; this checks the path, not the
// picture), when a v1 edge and a v2 edge (--model the bundle: its HELLO names the bundle's id and
// its LATENT frames are v2 streams) run the LATENT scheme at the same time, then the frames both
// send are answered (or dropped by latest-frame-wins) and both exit 0 after BYE.
TEST(EdgeLoopE2E, V1AndV2Edges_OneServerAnswersBoth) {
  const bool torch = EDGEGRASP_HAS_TORCH;
  const std::string bundle = kSrc + "/tests/data/codec_v2/bundle.egc";
  ServerProcess server(
      {"--codec", bundle + "=" + kSrc + "/models/codec/decoder_1" + (torch ? ".pt" : ".onnx")},
      {1});
  const std::vector<std::string> common = {"--scheme",
                                           "latent",
                                           "--frames",
                                           "6",
                                           "--objects",
                                           "1-3",
                                           "--max-age-ms",
                                           "60000",
                                           "--answer-timeout-ms",
                                           "120000"};
  auto v1_args = common;
  v1_args.insert(v1_args.end(), {"--point", "1"});
  auto v2_args = common;
  v2_args.insert(v2_args.end(), {"--model", bundle});
  EdgeProcess v1(server.port(), "mixed-v1", v1_args, "robot-1");
  EdgeProcess v2(server.port(), "mixed-v2", v2_args, "robot-2");
  ASSERT_EQ(v1.wait(240s), 0) << v1.stderr_text();
  ASSERT_EQ(v2.wait(240s), 0) << v2.stderr_text();
  for (const EdgeProcess* edge : {&v1, &v2}) {
    const auto lines = edge->lines();
    const auto summary = events(lines, "summary");
    ASSERT_EQ(summary.size(), 1u) << edge->stderr_text();
    // Frames captured before TLS is up are not sent (LATENT only); every frame sent is answered
    // or, superseded by the edge's next one while it waited (latest frame wins), dropped by the
    // server; none timed out and none failed.
    const auto& s = summary[0];
    EXPECT_GE(s.at("answered").get<int>(), 3) << s.dump();
    EXPECT_EQ(s.at("answered").get<int>() + s.at("dropped").get<int>(), s.at("sent").get<int>())
        << s.dump();
    EXPECT_EQ(s.at("timed_out").get<int>(), 0) << s.dump();
    EXPECT_TRUE(events(lines, "server_error").empty()) << edge->stderr_text();
    for (const auto& f : events(lines, "frame")) {
      if (f.at("scheme") == "LATENT") {
        EXPECT_GT(f.at("bytes").get<int>(), 0) << f.dump();
      }
    }
  }
  const auto log = server.log();
  EXPECT_NE(log.find("(v2 bundle"), std::string::npos) << log;
}
