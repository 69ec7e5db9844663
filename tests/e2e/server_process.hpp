#pragma once
// The real edgegrasp-server as a child process for end-to-end tests: TLS 1.3 with the test PKI,
// the shipped models (the codec points asked for, the detector), ports on loopback chosen by the
// server and read back from its --port-file, and its log kept for failure messages.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "edgegrasp/link/connection.hpp"
#include "edgegrasp/test_support/test_pki.hpp"

namespace edgegrasp::test {

namespace fs = std::filesystem;
namespace el = edgegrasp::link;
using namespace std::chrono_literals;

inline const std::string kSrc = EDGEGRASP_SOURCE_DIR;

// Starts args[0] with `args`, stdout to `out` and stderr to `err` (the same file when equal).
inline pid_t spawn(std::vector<std::string> args, const fs::path& out, const fs::path& err) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(err == out ? fd : ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), 2);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

// The exit status of `pid` (128 + signal when killed), or -1 if it is still running after
// `limit`; `pid` becomes -1 once reaped.
inline int wait_exit(pid_t& pid, std::chrono::milliseconds limit) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  do {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      pid = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(20ms);
  } while (std::chrono::steady_clock::now() < deadline);
  return -1;
}

inline std::pair<int, std::string> run_capture(const std::string& cmd) {
  FILE* pipe = ::popen((cmd + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return {-1, ""};
  std::string out;
  char chunk[512];
  while (std::fgets(chunk, sizeof chunk, pipe) != nullptr) out += chunk;
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

inline fs::path work_dir() {
  static const fs::path dir = [] {
    const auto d = fs::temp_directory_path() / ("edgegrasp-e2e-" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// robot-1 and robot-2; "intruder" has a valid certificate but is not listed.
inline std::string allowlist() {
  const auto path = (work_dir() / "allowlist.txt").string();
  std::ofstream(path) << "# e2e devices\nrobot-1\nrobot-2\n";
  return path;
}

class ServerProcess {
 public:
  explicit ServerProcess(std::vector<std::string> extra = {}, std::vector<int> codec_points = {0},
                         std::uint16_t port = 0) {
    const auto& pki = edgegrasp::test_support::test_pki_dir();
    port_file_ = work_dir() / ("ports-" + std::to_string(++count_));
    log_ = work_dir() / ("server-" + std::to_string(count_) + ".log");
    fs::remove(port_file_);
    const bool torch = EDGEGRASP_HAS_TORCH;
    std::vector<std::string> args = {
        EDGEGRASP_SERVER_BIN, "--port", std::to_string(port), "--metrics-port", "0", "--port-file",
        port_file_.string(), "--ca", pki + "/ca.crt", "--cert", pki + "/server.crt", "--key",
        pki + "/server.key", "--allowlist", allowlist(), "--backend", torch ? "torch" : "opencv",
        "--detector-dir", kSrc + "/models/detector", "--threads", "2", "--handshake-timeout-ms",
        "3000", "--max-delay-ms", "5",
        // The ASan server on a loaded 2-core machine takes seconds a
        // frame: no staleness deadline here (the batcher's and the
        // pipeline's tests cover it).
        "--max-queue-ms", "0"};
    for (int point : codec_points) {
      const auto base = kSrc + "/models/codec/";
      const auto n = std::to_string(point);
      args.push_back("--codec");
      args.push_back(base + "encoder_" + n + ".egm=" + base + "decoder_" + n +
                     (torch ? ".pt" : ".onnx"));
    }
    args.insert(args.end(), extra.begin(), extra.end());
    pid_ = spawn(std::move(args), log_, log_);
    // Loading LibTorch and the models takes seconds, more under ASan on a busy machine.
    const auto deadline = std::chrono::steady_clock::now() + 180s;
    while (!fs::exists(port_file_)) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        throw std::runtime_error("server exited at start:\n" + log());
      }
      if (std::chrono::steady_clock::now() > deadline)
        throw std::runtime_error("server start timed out:\n" + log());
      std::this_thread::sleep_for(50ms);
    }
    std::ifstream(port_file_) >> port_ >> metrics_port_;
  }
  ~ServerProcess() {
    if (pid_ > 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  // SIGTERM, then the exit status (or -1 if it did not exit in time).
  int terminate(std::chrono::seconds limit = 60s) {
    ::kill(pid_, SIGTERM);
    return wait_exit(pid_, limit);
  }
  [[nodiscard]] std::string log() const {
    std::ifstream in(log_);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  [[nodiscard]] std::uint16_t port() const { return port_; }
  [[nodiscard]] std::uint16_t metrics_port() const { return metrics_port_; }

  el::ConnectionOptions client(const std::string& device) const {
    const auto& pki = edgegrasp::test_support::test_pki_dir();
    el::ConnectionOptions o;
    o.port = port_;
    o.timeout = 60s;  // first inference under ASan warms LibTorch up
    o.tls = el::TlsFiles{pki + "/ca.crt", pki + "/devices/" + device + ".crt",
                         pki + "/devices/" + device + ".key", ""};
    return o;
  }
  std::string s_client(const std::string& flags) const {
    const auto& pki = edgegrasp::test_support::test_pki_dir();
    return run_capture("timeout 20 openssl s_client -connect 127.0.0.1:" + std::to_string(port_) +
                       " -CAfile " + pki + "/ca.crt -ign_eof " + flags + " < /dev/null")
        .second;
  }

 private:
  static inline int count_ = 0;
  pid_t pid_ = -1;
  fs::path port_file_, log_;
  std::uint16_t port_ = 0, metrics_port_ = 0;
};

}  // namespace edgegrasp::test
