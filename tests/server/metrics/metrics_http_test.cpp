#include <gtest/gtest.h>

#include <atomic>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include <sys/socket.h>

#include "../descriptor_exhaustion.hpp"
#include "edgegrasp/server/metrics/http_server.hpp"
#include "edgegrasp/server/metrics/prometheus_text.hpp"

namespace asio = boost::asio;
namespace http = boost::beast::http;
namespace em = edgegrasp::server::metrics;
using tcp = asio::ip::tcp;
using namespace std::chrono_literals;

namespace {

struct Reply {
  unsigned status = 0;
  std::string content_type;
  std::string body;
};

Reply get(unsigned short port, const std::string& target,
          std::chrono::milliseconds before_request = std::chrono::milliseconds(0)) {
  asio::io_context io;
  tcp::socket socket(io);
  socket.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  std::this_thread::sleep_for(before_request);
  // A listener that stopped accepting leaves the connection in its backlog: fail, not hang.
  const timeval timeout{5, 0};
  ::setsockopt(socket.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  http::request<http::empty_body> req(http::verb::get, target, 11);
  req.set(http::field::host, "127.0.0.1");
  http::write(socket, req);
  boost::beast::flat_buffer buffer;
  http::response<http::string_body> res;
  http::read(socket, buffer, res);
  return {res.result_int(), std::string(res[http::field::content_type]), res.body()};
}

class MetricsHttp : public ::testing::Test {
 protected:
  void SetUp() override {
    metrics_.frame_in("robot-1");
    metrics_.frame_done("robot-1");
    metrics_.frame_in("robot \"quoted\"");
    metrics_.queue_seconds.observe(0.003);
    metrics_.batch_size.observe(4);
    metrics_.connections_open = 2;
    server_ = std::make_unique<em::HttpServer>(
        io_, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0),
        em::HttpServer::Handlers{[this] { return em::render_prometheus(metrics_); },
                                 [this] { return ready_.load(); }});
    server_->start();
    thread_ = std::thread([this] { io_.run(); });
  }
  void TearDown() override {
    server_->stop();
    thread_.join();  // run() returns once the acceptor is closed and exchanges are done
  }
  asio::io_context io_;
  em::ServerMetrics metrics_;
  std::atomic<bool> ready_{false};
  std::unique_ptr<em::HttpServer> server_;
  std::thread thread_;
};

}  // namespace

TEST_F(MetricsHttp, Healthz_AlwaysOk) {
  EXPECT_EQ(get(server_->port(), "/healthz").status, 200U);
}

TEST_F(MetricsHttp, Readyz_FollowsReadinessCallback) {
  EXPECT_EQ(get(server_->port(), "/readyz").status, 503U);
  ready_ = true;
  EXPECT_EQ(get(server_->port(), "/readyz").status, 200U);
}

TEST_F(MetricsHttp, UnknownPath_Is404) {
  EXPECT_EQ(get(server_->port(), "/nope").status, 404U);
}

// Given real metrics served over HTTP, when promtool checks the body, then it reports no problem.
TEST_F(MetricsHttp, Metrics_PassesPromtoolCheck) {
  const auto reply = get(server_->port(), "/metrics");
  ASSERT_EQ(reply.status, 200U);
  EXPECT_EQ(reply.content_type, "text/plain; version=0.0.4; charset=utf-8");
  EXPECT_NE(reply.body.find("edgegrasp_connections_open 2\n"), std::string::npos);
  EXPECT_NE(reply.body.find("device=\"robot \\\"quoted\\\"\""), std::string::npos);

  const std::string promtool = EDGEGRASP_PROMTOOL;
  if (promtool.empty()) GTEST_SKIP() << "promtool not installed (Debian package prometheus)";
  const std::string path = ::testing::TempDir() + "edgegrasp_metrics.txt";
  std::ofstream(path) << reply.body;
  const std::string cmd = promtool + " check metrics < " + path + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char chunk[256];
  while (std::fgets(chunk, sizeof chunk, pipe) != nullptr) output += chunk;
  const int status = ::pclose(pipe);
  EXPECT_EQ(status, 0) << output;
  EXPECT_EQ(output, "") << "promtool lint findings:\n" << output;
}

// Given the process out of descriptors while a scraper connects, when descriptors are free
// again, then the listener is still accepting: /healthz answers (before, the first failed
// accept stopped it for good and a kubelet would have restarted a healthy server).
TEST_F(MetricsHttp, OutOfDescriptors_ListenerKeepsAccepting) {
  // The paths this test takes, once with descriptors to spare: under UBSan the first run of a
  // code path checks types through a pipe(2), which fails (a false report) once the table is
  // full. So: an exchange, and one whose request comes after the server has started to wait.
  ASSERT_EQ(get(server_->port(), "/healthz").status, 200U);
  ASSERT_EQ(get(server_->port(), "/healthz", 200ms).status, 200U);
  asio::io_context io;
  tcp::socket early(io);
  early.open(tcp::v4());
  {
    edgegrasp::test::DescriptorExhaustion exhausted;
    early.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), server_->port()));
    std::this_thread::sleep_for(300ms);
  }
  EXPECT_EQ(get(server_->port(), "/healthz").status, 200U);
  EXPECT_EQ(get(server_->port(), "/healthz").status, 200U);
}

// A probe-only instance (no metrics handler) answers health and readiness, and 404 for
// /metrics: the device-labelled figures never reach the probe network.
TEST(MetricsHttpProbes, ProbeOnly_ServesHealthAndReadinessNotMetrics) {
  asio::io_context io;
  std::atomic<bool> ready{true};
  em::HttpServer probes(io, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0),
                        em::HttpServer::Handlers{{}, [&ready] { return ready.load(); }});
  probes.start();
  std::thread t([&io] { io.run(); });
  EXPECT_EQ(get(probes.port(), "/healthz").status, 200U);
  EXPECT_EQ(get(probes.port(), "/readyz").status, 200U);
  EXPECT_EQ(get(probes.port(), "/metrics").status, 404U);
  probes.stop();
  t.join();
}
