// The DBC (hal/emulator/edgegrasp-gripper.dbc): the committed file is the generated one; another
// node id moves exactly the node-relative COB-IDs; the PDO table it is written from is the mapping
// the real driver configures on the emulator; and the frames of a real bring-up and grip (the
// golden tests/hal/emulator/dbc_move.frames that dbc_decode_test.py decodes with canmatrix) are
// what driver and emulator exchange.
#include "edgegrasp/hal/emulator/dbc.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "edgegrasp/hal/canopen/gripper_driver.hpp"
#include "edgegrasp/hal/canopen/protocol.hpp"
#include "edgegrasp/hal/emulator/gripper_node.hpp"
#include "edgegrasp/hal/emulator/pdo_layout.hpp"
#include "edgegrasp/hal/sim/memory_can_bus.hpp"

namespace edgegrasp::hal::emulator {
namespace {

using namespace std::chrono_literals;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(GripperDbc, CommittedFileIsGenerated) {
  const std::string path =
      std::string(EDGEGRASP_SOURCE_DIR) + "/hal/emulator/edgegrasp-gripper.dbc";
  std::ifstream in(path);
  ASSERT_TRUE(in.good()) << "missing " << path;
  EXPECT_EQ(read_file(path), gripper_dbc())
      << "hal/emulator/edgegrasp-gripper.dbc is stale; regenerate it with\n"
         "  <build>/hal/tools/edgegrasp-gripper-eds --dbc hal/emulator/edgegrasp-gripper.dbc";
}

// Every place a DBC names a message id: BO_, CM_ BO_/SG_, VAL_.
const std::regex kIdField(R"(^(BO_ |CM_ BO_ |CM_ SG_ |VAL_ )(\d+)( .*)$)");

/// The ids the DBC defines, from its BO_ lines, in order.
std::vector<uint32_t> message_ids(const std::string& dbc) {
  std::vector<uint32_t> ids;
  std::istringstream in(dbc);
  std::smatch m;
  for (std::string line; std::getline(in, line);)
    if (std::regex_match(line, m, kIdField) && m[1] == "BO_ ")
      ids.push_back(static_cast<uint32_t>(std::stoul(m[2])));
  return ids;
}

/// `dbc` with every node-relative id (all but NMT 0x000 and SYNC 0x080) moved by `delta`.
std::string shift_ids(const std::string& dbc, int delta) {
  std::string out;
  std::istringstream in(dbc);
  std::smatch m;
  for (std::string line; std::getline(in, line);) {
    if (std::regex_match(line, m, kIdField)) {
      const long id = std::stol(m[2]);
      const long moved = (id == 0x000 || id == 0x080) ? id : id + delta;
      line = m[1].str() + std::to_string(moved) + m[3].str();
    }
    out += line + "\n";
  }
  return out;
}

TEST(GripperDbc, OtherNodeIds_OnlyNodeRelativeCobIdsMove) {
  const uint8_t base = NodeConfig{}.node_id;
  const std::string reference = make_dbc(base);
  const std::vector<uint32_t> ref_ids = message_ids(reference);
  ASSERT_EQ(ref_ids.size(), 6U) << "NMT, SYNC, EMCY, RPDO1, TPDO1, heartbeat";
  for (const uint8_t node : {uint8_t{1}, uint8_t{127}}) {
    SCOPED_TRACE("node " + std::to_string(node));
    const std::string dbc = make_dbc(node);
    const int delta = int{node} - int{base};
    EXPECT_EQ(dbc, shift_ids(reference, delta)) << "only the COB-IDs may change";
    const std::vector<uint32_t> ids = message_ids(dbc);
    ASSERT_EQ(ids.size(), ref_ids.size());
    const std::vector<uint32_t> want = {canopen::kCobNmt,          0x080U,
                                        canopen::kCobEmcy + node,  canopen::kCobRpdo1 + node,
                                        canopen::kCobTpdo1 + node, canopen::kCobHeartbeat + node};
    EXPECT_EQ(ids, want);
  }
}

TEST(GripperDbc, PdoMessagesFollowTheTable) {
  const std::string dbc = gripper_dbc();
  const uint8_t node = NodeConfig{}.node_id;
  for (const PdoLayout& pdo : kGripperPdos) {
    const std::string bo = "BO_ " + std::to_string(pdo.cob_id(node)) + " " + pdo.name + ": " +
                           std::to_string(pdo.bytes()) + " ";
    EXPECT_NE(dbc.find(bo), std::string::npos) << bo;
    unsigned at = 0;
    for (const PdoSignal& s : pdo.signals) {
      const std::string sg = std::string(" SG_ ") + s.name + " : " + std::to_string(at) + "|" +
                             std::to_string(s.bits) + "@1" + (s.is_signed ? "-" : "+");
      EXPECT_NE(dbc.find(sg), std::string::npos) << sg;
      at += s.bits;
    }
  }
}

/// The real driver against the emulator on the in-memory bus, in virtual time.
class DbcTraffic : public ::testing::Test {
 protected:
  VirtualClock clock;
  sim::MemoryCanNetwork net{clock};
  std::unique_ptr<sim::MemoryCanPort> master_port = net.attach(1024);
  std::unique_ptr<sim::MemoryCanPort> node_port = net.attach(1024);
  std::unique_ptr<sim::MemoryCanPort> user = net.attach(4096);
  NodeConfig node_config = [] {
    NodeConfig c;
    c.object_position = 30000;  // a 30 mm object
    return c;
  }();
  GripperNode node{*node_port, node_config};
  canopen::GripperDriver driver{*master_port, clock, canopen::GripperConfig{}};

  void SetUp() override {
    node.boot(clock.now());
    ASSERT_EQ(driver.start(), canopen::Error::kNone);
    ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kIdle; }, 2s));
  }
  template <class Pred>
  bool run_until(Pred done, Duration limit) {
    const TimePoint end = clock.now() + limit;
    while (clock.now() < end) {
      clock.advance(1ms);
      node.step(clock.now());
      driver.poll(clock.now());
      if (done()) return true;
    }
    return false;
  }
};

TEST_F(DbcTraffic, DriverConfiguresTheTableMapping) {
  const uint8_t n = node_config.node_id;
  for (const PdoLayout& pdo : kGripperPdos) {
    const bool rx = pdo.direction == canopen::PdoDirection::kReceive;
    const uint16_t comm = static_cast<uint16_t>((rx ? 0x1400 : 0x1800) + pdo.number - 1);
    const uint16_t map = static_cast<uint16_t>((rx ? 0x1600 : 0x1A00) + pdo.number - 1);
    SCOPED_TRACE(pdo.name);
    EXPECT_EQ(node.od().get(comm, 1), pdo.cob_id(n));
    ASSERT_EQ(node.od().get(map, 0), pdo.signals.size());
    for (std::size_t i = 0; i < pdo.signals.size(); ++i)
      EXPECT_EQ(node.od().get(map, static_cast<uint8_t>(i + 1)), pdo.signals[i].entry().encoded())
          << "entry " << i + 1;
  }
}

// Bring-up, open to 60 mm, close on the 30 mm object, then an injected over-current EMCY; the
// DBC's messages only (no SDO), each frame kept when it differs from the last one with its id
// (TPDO1: when its statusword differs).
TEST_F(DbcTraffic, MoveFrames_MatchGolden) {
  ASSERT_EQ(driver.open(0.060, clock.now()), GripperResult::kAccepted);
  ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kIdle; }, 3s));
  ASSERT_EQ(driver.close(40.0, clock.now()), GripperResult::kAccepted);
  ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kHolding; }, 3s));
  run_until([] { return false; }, 100ms);
  ASSERT_EQ(user->send(*parse_can_frame("60A#2B01200010230000")), CanResult::kOk);
  ASSERT_TRUE(run_until([&] { return driver.state().mode == GripperMode::kFault; }, 1s));
  run_until([] { return false; }, 100ms);

  const std::vector<uint32_t> ids = message_ids(gripper_dbc());
  const uint32_t tpdo = kGripperPdos[1].cob_id(node_config.node_id);
  std::map<uint32_t, std::string> last;
  std::string got;
  for (const CanFrame& f : net.log()) {
    if (std::find(ids.begin(), ids.end(), f.id) == ids.end()) continue;
    const std::string text = to_string(f);
    // A moving drive sends a TPDO per inhibit time: keep those where the statusword changes.
    const std::string key = f.id == tpdo ? text.substr(0, text.find('#') + 5) : text;
    if (last[f.id] == key) continue;
    last[f.id] = key;
    got += text + "\n";
  }
  const std::string golden =
      std::string(EDGEGRASP_SOURCE_DIR) + "/tests/hal/emulator/dbc_move.frames";
  std::string want;
  {
    std::istringstream in(read_file(golden));
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#') want += line.substr(0, line.find(' ')) + "\n";
  }
  if (got != want) {
    std::ofstream("dbc_move.frames.got") << got;
    ADD_FAILURE() << "the frames differ from tests/hal/emulator/dbc_move.frames; the new ones are "
                     "in dbc_move.frames.got in the test's working directory:\n"
                  << got;
  }
}

}  // namespace
}  // namespace edgegrasp::hal::emulator
