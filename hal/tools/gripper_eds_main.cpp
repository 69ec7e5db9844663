// edgegrasp-gripper-eds: writes the emulator's CiA 306 EDS to FILE (or stdout), generated from
// the object dictionary the emulator answers with. Regenerate the committed copy with
//   edgegrasp-gripper-eds hal/emulator/edgegrasp-gripper.eds
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "edgegrasp/hal/emulator/eds.hpp"

int main(int argc, char** argv) {
  if (argc > 2 ||
      (argc == 2 && (std::strcmp(argv[1], "-h") == 0 || std::strcmp(argv[1], "--help") == 0))) {
    std::fprintf(stderr, "usage: edgegrasp-gripper-eds [FILE]\n");
    return argc > 2 ? 2 : 0;
  }
  const std::string eds = edgegrasp::hal::emulator::gripper_eds();
  if (argc == 1) {
    std::cout << eds;
    return std::cout.good() ? 0 : 1;
  }
  std::ofstream out(argv[1], std::ios::binary | std::ios::trunc);
  out << eds;
  out.close();
  if (!out) {
    std::fprintf(stderr, "edgegrasp-gripper-eds: cannot write %s\n", argv[1]);
    return 1;
  }
  return 0;
}
