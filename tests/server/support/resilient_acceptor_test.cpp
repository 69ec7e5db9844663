// The listener under descriptor exhaustion, in one process: client sockets are made first, then
// the descriptor table is filled to its (lowered) limit, then the clients connect, so every
// accept fails with EMFILE until the filler is released.
#include "edgegrasp/server/support/resilient_acceptor.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <thread>
#include <vector>

#include "../descriptor_exhaustion.hpp"

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using edgegrasp::server::support::ResilientAcceptor;
using namespace std::chrono_literals;

namespace {

class ResilientAcceptorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    acceptor_.listen({asio::ip::make_address("127.0.0.1"), 0});
    acceptor_.start([this](tcp::socket s) {
      ++accepted_;
      const std::lock_guard lock(mutex_);
      sockets_.push_back(std::move(s));
    });
    thread_ = std::thread([this] { io_.run(); });
  }
  void TearDown() override {
    acceptor_.close();
    work_.reset();
    io_.stop();
    thread_.join();
  }
  template <class Pred>
  static bool wait_for(Pred pred, std::chrono::milliseconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (!pred()) {
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(5ms);
    }
    return true;
  }

  asio::io_context io_;
  asio::executor_work_guard<asio::io_context::executor_type> work_ = asio::make_work_guard(io_);
  ResilientAcceptor acceptor_{io_, "test port"};
  std::atomic<int> accepted_{0};
  std::mutex mutex_;
  std::vector<tcp::socket> sockets_;
  std::thread thread_;
};

}  // namespace

TEST_F(ResilientAcceptorTest, AcceptsConnections) {
  asio::io_context io;
  tcp::socket c(io);
  c.connect({asio::ip::make_address("127.0.0.1"), acceptor_.port()});
  EXPECT_TRUE(wait_for([&] { return accepted_ == 1; }, 5s));
  EXPECT_EQ(acceptor_.accept_errors(), 0U);
}

// Given a process out of descriptors, when clients connect, then accepting fails and backs off
// (a handful of attempts, not a spin), and once descriptors are free again every waiting client
// is accepted: the listener never stops on its own. (The acceptor's two reserve descriptors are
// part of the full table; it lets them go at the first EMFILE, so it may take one or two
// clients before the filler is released.)
TEST_F(ResilientAcceptorTest, OutOfDescriptors_BacksOffThenRecovers) {
  asio::io_context io;
  // One connection first, with descriptors to spare: under UBSan the first run of a code path
  // checks types through a pipe(2), which fails (a false report) once the table is full.
  tcp::socket warm(io);
  warm.connect({asio::ip::make_address("127.0.0.1"), acceptor_.port()});
  ASSERT_TRUE(wait_for([&] { return accepted_ == 1; }, 5s));
  std::vector<tcp::socket> clients;
  for (int i = 0; i < 3; ++i) {
    clients.emplace_back(io);
    clients.back().open(tcp::v4());
  }
  edgegrasp::test::DescriptorExhaustion exhausted;
  for (auto& c : clients) c.connect({asio::ip::make_address("127.0.0.1"), acceptor_.port()});
  const bool failed = wait_for([&] { return acceptor_.accept_errors() >= 2; }, 3s);
  std::this_thread::sleep_for(500ms);
  const auto errors = acceptor_.accept_errors();
  exhausted.release();
  EXPECT_TRUE(failed) << "accept never failed: the descriptor table was not full";
  EXPECT_LE(accepted_.load(), 3);
  // 5 ms doubling to 1 s: about 8 attempts in the first second. A spin would make thousands.
  EXPECT_LT(errors, 40U);
  EXPECT_TRUE(wait_for([&] { return accepted_ == 4; }, 5s)) << "accepted " << accepted_.load();
}

TEST_F(ResilientAcceptorTest, CloseStopsAcceptingAndIsIdempotent) {
  const auto port = acceptor_.port();
  acceptor_.close();
  acceptor_.close();
  std::this_thread::sleep_for(50ms);
  asio::io_context io;
  tcp::socket c(io);
  boost::system::error_code ec;
  c.connect({asio::ip::make_address("127.0.0.1"), port}, ec);
  EXPECT_TRUE(ec) << "connected to a closed listener";
}
