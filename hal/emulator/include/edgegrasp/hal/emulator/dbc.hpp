#pragma once
// A Vector CAN database (DBC) of the gripper's bus traffic, so cantools/canmatrix/SavvyCAN and
// candump decoders show named signals: RPDO1/TPDO1 from the one PDO table (pdo_layout.hpp), plus
// NMT, SYNC, EMCY and heartbeat. Generated; the committed hal/emulator/edgegrasp-gripper.dbc is
// `edgegrasp-gripper-eds --dbc hal/emulator/edgegrasp-gripper.dbc` and a test keeps them equal.
#include <cstdint>
#include <string>

namespace edgegrasp::hal::emulator {

/// The DBC text for a gripper with this node id (1..127): every node-relative COB-ID is
/// function code + node_id, NMT (0x000) and SYNC (0x080) are fixed; nothing else depends on the
/// id. Deterministic, "\n" line ends.
std::string make_dbc(uint8_t node_id);

/// make_dbc for the emulator's default node id (NodeConfig{}.node_id).
std::string gripper_dbc();

}  // namespace edgegrasp::hal::emulator
