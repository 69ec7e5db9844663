// edgegrasp-gripper-eds: writes the emulator's CiA 306 EDS to FILE (or stdout), generated from
// the object dictionary the emulator answers with, and with --dbc the DBC of its bus traffic
// (PDO signals, NMT, SYNC, EMCY, heartbeat) for cantools/canmatrix/candump users. Regenerate the
// committed copies with
//   edgegrasp-gripper-eds hal/emulator/edgegrasp-gripper.eds
//   edgegrasp-gripper-eds --dbc hal/emulator/edgegrasp-gripper.dbc
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "edgegrasp/hal/canopen/protocol.hpp"
#include "edgegrasp/hal/emulator/dbc.hpp"
#include "edgegrasp/hal/emulator/eds.hpp"
#include "edgegrasp/hal/emulator/gripper_node.hpp"

namespace {

constexpr const char* kUsage =
    "usage: edgegrasp-gripper-eds [--node-id N] [--dbc DBC_FILE] [EDS_FILE]\n"
    "  EDS_FILE      write the EDS there (\"-\" or none: stdout, unless --dbc is given)\n"
    "  --dbc FILE    write the DBC there (\"-\": stdout)\n"
    "  --node-id N   node id 1..127 (default 10); COB-IDs in the DBC follow it, the EDS uses\n"
    "                $NODEID and does not change\n";

bool write(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::cout << text;
    std::cout.flush();
    return std::cout.good();
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) {
    std::fprintf(stderr, "edgegrasp-gripper-eds: cannot write %s\n", path.c_str());
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  namespace emu = edgegrasp::hal::emulator;
  std::string eds_path;
  std::string dbc_path;
  emu::NodeConfig config;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") {
      std::fputs(kUsage, stdout);
      return 0;
    }
    if ((arg == "--dbc" || arg == "--node-id") && i + 1 >= argc) {
      std::fprintf(stderr, "edgegrasp-gripper-eds: %s needs a value\n%s", arg.c_str(), kUsage);
      return 2;
    }
    if (arg == "--dbc") {
      dbc_path = argv[++i];
    } else if (arg == "--node-id") {
      const char* text = argv[++i];
      char* end = nullptr;
      const long id = std::strtol(text, &end, 0);
      if (end == text || *end != '\0' || id < 1 || id > edgegrasp::hal::canopen::kMaxNodeId) {
        std::fprintf(stderr, "edgegrasp-gripper-eds: node id must be 1..127, got %s\n", text);
        return 2;
      }
      config.node_id = static_cast<uint8_t>(id);
    } else if (eds_path.empty() && (arg == "-" || arg.rfind('-', 0) != 0)) {
      eds_path = arg;
    } else {
      std::fprintf(stderr, "edgegrasp-gripper-eds: unexpected argument %s\n%s", arg.c_str(),
                   kUsage);
      return 2;
    }
  }
  // assign(1, c), not = "-": GCC 12 at -O3 reports a false -Wrestrict for the latter.
  if (eds_path.empty() && dbc_path.empty()) eds_path.assign(1, '-');
  if (!eds_path.empty()) {
    emu::EdsInfo info;
    info.node_id = config.node_id;
    if (!write(eds_path, emu::make_eds(emu::GripperNode::make_object_dictionary(config), info)))
      return 1;
  }
  if (!dbc_path.empty() && !write(dbc_path, emu::make_dbc(config.node_id))) return 1;
  return 0;
}
