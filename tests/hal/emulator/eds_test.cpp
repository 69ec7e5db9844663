// The committed EDS equals the generated one, and read back with a parser of its own it lists
// exactly the objects the emulator answers over SDO, with their data types and access.
#include "edgegrasp/hal/emulator/eds.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "edgegrasp/hal/canopen/protocol.hpp"
#include "edgegrasp/hal/emulator/gripper_node.hpp"
#include "edgegrasp/hal/sim/memory_can_bus.hpp"

namespace edgegrasp::hal::emulator {
namespace {

using Section = std::map<std::string, std::string>;

/// A minimal CiA 306 reader: sections of key=value lines.
std::map<std::string, Section> parse_ini(const std::string& text) {
  std::map<std::string, Section> out;
  std::istringstream in(text);
  std::string line;
  std::string current;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == ';') continue;
    if (line.front() == '[' && line.back() == ']') {
      current = line.substr(1, line.size() - 2);
      out[current];
      continue;
    }
    const auto eq = line.find('=');
    if (eq != std::string::npos) out[current][line.substr(0, eq)] = line.substr(eq + 1);
  }
  return out;
}

struct EdsVar {
  uint16_t type = 0;
  std::string access;
  std::string default_value;
};

/// index:sub -> variable, from the object sections of an EDS (VAR 0x7 and RECORD/ARRAY 0x8/0x9).
std::map<uint32_t, EdsVar> eds_variables(const std::map<std::string, Section>& ini) {
  std::map<uint32_t, EdsVar> vars;
  for (const auto& [name, sec] : ini) {
    if (name.size() < 4 || name.find_first_not_of("0123456789ABCDEFabcdef") < 4) continue;
    const auto index = static_cast<uint16_t>(std::stoul(name.substr(0, 4), nullptr, 16));
    uint8_t sub = 0;
    if (name.size() == 4) {
      if (sec.at("ObjectType") != "0x7") continue;  // a record: its subs follow
    } else if (name.compare(4, 3, "sub") == 0) {
      sub = static_cast<uint8_t>(std::stoul(name.substr(7), nullptr, 16));
    } else {
      continue;
    }
    EdsVar v;
    v.type = static_cast<uint16_t>(std::stoul(sec.at("DataType"), nullptr, 16));
    v.access = sec.at("AccessType");
    v.default_value = sec.at("DefaultValue");
    vars[(uint32_t{index} << 8) | sub] = v;
  }
  return vars;
}

TEST(Eds, CommittedFileEqualsGenerated) {
  const std::string path =
      std::string(EDGEGRASP_SOURCE_DIR) + "/hal/emulator/edgegrasp-gripper.eds";
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in.good()) << path;
  std::stringstream committed;
  committed << in.rdbuf();
  EXPECT_EQ(committed.str(), gripper_eds())
      << "regenerate: edgegrasp-gripper-eds hal/emulator/edgegrasp-gripper.eds";
}

TEST(Eds, ObjectListsNameEveryObjectOnce) {
  const auto ini = parse_ini(gripper_eds());
  std::set<std::string> listed;
  for (const char* list : {"MandatoryObjects", "OptionalObjects", "ManufacturerObjects"}) {
    const Section& sec = ini.at(list);
    const int n = std::stoi(sec.at("SupportedObjects"));
    for (int i = 1; i <= n; ++i) {
      const std::string index = sec.at(std::to_string(i)).substr(2);  // "0x1000" -> "1000"
      EXPECT_TRUE(listed.insert(index).second) << index;
      ASSERT_TRUE(ini.count(index)) << "listed but no section: " << index;
      if (ini.at(index).at("ObjectType") != "0x7") {
        int subs = 0;
        for (const auto& [name, s] : ini)
          if (name.size() > 4 && name.compare(0, 4, index) == 0) ++subs;
        EXPECT_EQ(std::to_string(subs), ini.at(index).at("SubNumber")) << index;
      }
    }
  }
  for (const auto& [name, sec] : ini) {
    if (name.size() == 4 && name.find_first_not_of("0123456789ABCDEF") == std::string::npos) {
      EXPECT_TRUE(listed.count(name)) << "section not in an object list: " << name;
    }
  }
  EXPECT_EQ(ini.at("MandatoryObjects").at("SupportedObjects"), "3");
}

// Given the EDS and the emulator on the in-memory bus, when every index 0x1000..0x6FFF (sub 0,
// and every sub of the indices it has) is uploaded by SDO, then the emulator answers exactly the
// EDS entries, with the size of their data type; write-only ones abort 0x06010001.
TEST(Eds, ListsExactlyTheObjectsTheEmulatorAnswers) {
  const auto vars = eds_variables(parse_ini(gripper_eds()));
  ASSERT_GT(vars.size(), 40U);
  VirtualClock clock;
  sim::MemoryCanNetwork net{clock};
  auto node_port = net.attach(16);
  auto user = net.attach(16);
  GripperNode node{*node_port, NodeConfig{}};
  node.boot(clock.now());
  CanFrame f;
  while (user->receive(f) == CanResult::kOk) {
  }
  // The upload initiate answer: {scs byte, value or size, abort code}.
  const auto upload = [&](uint16_t index, uint8_t sub) {
    CanFrame req = CanFrame::make(0x60A, {0x40, 0, 0, sub, 0, 0, 0, 0});
    canopen::put_u16(req.data, 1, index);
    EXPECT_EQ(user->send(req), CanResult::kOk);
    node.step(clock.now());
    CanFrame resp;
    EXPECT_EQ(user->receive(resp), CanResult::kOk);
    if ((resp.data[0] & 0xE0) == 0x40 && (resp.data[0] & 0x02) == 0) {  // segmented: abort it
      CanFrame abort = CanFrame::make(0x60A, {0x80, 0, 0, sub, 0, 0, 0, 0});
      canopen::put_u16(abort.data, 1, index);
      canopen::put_u32(abort.data, 4, 0x0504'0000);
      EXPECT_EQ(user->send(abort), CanResult::kOk);
      node.step(clock.now());
    }
    return resp;
  };
  const std::map<uint16_t, int> type_bytes{{0x0002, 1}, {0x0003, 2}, {0x0004, 4},
                                           {0x0005, 1}, {0x0006, 2}, {0x0007, 4}};
  std::set<uint16_t> indices;
  for (const auto& [key, v] : vars) indices.insert(static_cast<uint16_t>(key >> 8));
  int answered = 0;
  for (uint32_t index = 0x1000; index <= 0x6FFF; ++index) {
    const auto i16 = static_cast<uint16_t>(index);
    if (!indices.count(i16)) {
      const CanFrame r = upload(i16, 0);
      ASSERT_EQ(canopen::get_u32(r.data, 4), canopen::kAbortNoObject) << std::hex << index;
      continue;
    }
    for (uint32_t sub = 0; sub <= 0xFF; ++sub) {
      const CanFrame r = upload(i16, static_cast<uint8_t>(sub));
      const auto it = vars.find((index << 8) | sub);
      const std::string where = to_string(r);
      if (it == vars.end()) {
        ASSERT_EQ(r.data[0], canopen::kSdoAbort) << where;
        ASSERT_EQ(canopen::get_u32(r.data, 4), canopen::kAbortNoSubindex) << where;
        continue;
      }
      ++answered;
      const EdsVar& v = it->second;
      if (v.access == "wo") {
        EXPECT_EQ(canopen::get_u32(r.data, 4), canopen::kAbortWriteOnly) << where;
        continue;
      }
      ASSERT_NE(r.data[0], canopen::kSdoAbort) << where;
      if (v.type == 0x0009) {  // VISIBLE_STRING: its length, expedited or segmented
        const bool expedited = (r.data[0] & 0x02) != 0;
        const std::size_t size =
            expedited ? 4U - ((r.data[0] >> 2) & 3U) : canopen::get_u32(r.data, 4);
        EXPECT_EQ(size, v.default_value.size()) << where;
        continue;
      }
      ASSERT_EQ(r.data[0] & 0x03, 0x03) << "expedited, size indicated: " << where;
      EXPECT_EQ(4 - ((r.data[0] >> 2) & 3), type_bytes.at(v.type)) << where;
    }
  }
  EXPECT_EQ(answered, static_cast<int>(vars.size()));
}

}  // namespace
}  // namespace edgegrasp::hal::emulator
