#include "edgegrasp/server/net/allowlist.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "edgegrasp/server/net/peer_identity.hpp"

namespace en = edgegrasp::server::net;

namespace {
std::string write_file(const std::string& name, const std::string& text) {
  const auto path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST(Allowlist, Load_IgnoresCommentsBlankLinesAndWhitespace) {
  const auto path = write_file("allow1.txt", "# robots\nrobot-1\n\n  robot-2  # lab\r\n");
  const auto list = en::Allowlist::load(path);
  EXPECT_EQ(list.size(), 2U);
  EXPECT_TRUE(list.allows("robot-1"));
  EXPECT_TRUE(list.allows("robot-2"));
  EXPECT_FALSE(list.allows("robot-3"));
  EXPECT_FALSE(list.allows("robot"));
}

TEST(Allowlist, Load_RejectsMalformedIdWithLineNumber) {
  const auto path = write_file("allow2.txt", "robot-1\nrobot two\n");
  try {
    (void)en::Allowlist::load(path);
    FAIL() << "accepted a malformed id";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
}

TEST(Allowlist, Load_MissingFileThrows) {
  EXPECT_THROW((void)en::Allowlist::load("/nonexistent/allowlist"), std::runtime_error);
}

TEST(PeerIdentity, ValidDeviceId_FollowsSpecAlphabetAndLength) {
  EXPECT_TRUE(en::valid_device_id("robot-1.lab_A"));
  EXPECT_FALSE(en::valid_device_id(""));
  EXPECT_FALSE(en::valid_device_id(std::string(65, 'a')));
  EXPECT_TRUE(en::valid_device_id(std::string(64, 'a')));
  EXPECT_FALSE(en::valid_device_id(std::string("robot\0x", 7)));
  EXPECT_FALSE(en::valid_device_id("robot/1"));
}
