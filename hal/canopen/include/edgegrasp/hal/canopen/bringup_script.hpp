#pragma once
// The SDO bring-up script of the CiA 402 gripper, one SDO transfer at a time:
// read 0x1000 (a node that is not a CiA 402 drive is refused before anything changes it); NMT
// pre-operational; heartbeat producer 0x1017; RPDO1 and TPDO1 mapping (pdo_configuration);
// 0x6060 = 1 (profile position) and 0x6061 checked; profile velocity 0x6081; read 0x6064; NMT
// start. Frame for frame: tests/data/hal_hil/bringup.frames.
//
// It sends on the SDO client and the transmitter it is given and reports what failed as a Fault;
// it never raises one itself.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "edgegrasp/hal/canopen/fault.hpp"
#include "edgegrasp/hal/canopen/gripper_config.hpp"
#include "edgegrasp/hal/canopen/pdo_mapping.hpp"
#include "edgegrasp/hal/canopen/sdo_client.hpp"
#include "edgegrasp/hal/canopen/transmitter.hpp"

namespace edgegrasp::hal::canopen {

class BringUpScript {
 public:
  enum class Status : uint8_t {
    kIdle,     ///< not begun
    kRunning,  ///< a transfer is under way (or waits for the SDO channel)
    kDone,     ///< every step succeeded and NMT start went out
    kFailed,   ///< stopped at the failing step; fault() says why
  };

  /// The steps are built here, once: `config`, `rpdo` and `tpdo` are not kept. A PDO of more than
  /// 8 entries makes begin() fail with kInvalidConfig, sending nothing.
  BringUpScript(Transmitter& tx, SdoClient& sdo, const GripperConfig& config, const PdoConfig& rpdo,
                const PdoConfig& tpdo);

  /// Runs the script from its first step (also after a fault); the first request goes out now
  /// unless the SDO channel is busy.
  Status begin(TimePoint now);
  /// Advances on the SDO client's result; call once per poll while kRunning, after the client was
  /// offered the poll's frames.
  Status step(TimePoint now);

  Status status() const { return status_; }
  /// Why the script stopped (status() == kFailed).
  const Fault& fault() const { return fault_; }
  /// The value that made the script refuse the node: 0x1000 for kWrongDeviceType, 0x6061 for
  /// kModeNotAccepted. Kept until the next refusal.
  uint32_t refused_value() const { return refused_value_; }
  /// 0x6064 as read by the script's last step; nullopt until that read succeeded.
  std::optional<int32_t> position() const { return position_; }
  /// Number of SDO transfers in the script.
  std::size_t size() const { return size_; }

 private:
  struct Step {
    enum class Kind : uint8_t { kWrite, kReadDeviceType, kReadMode, kReadPosition };
    Kind kind = Kind::kWrite;
    SdoWrite sdo;
  };
  // 6 single steps, plus per PDO 5 writes (RPDO; TPDO 6 with its event timer) and one per entry.
  // A PDO carries at most 8 entries (64 bits, 8 or more each): 6 + 13 + 14 = 33. The driver's
  // two-entry PDOs need 21.
  static constexpr std::size_t kMaxSteps = 33;

  void add(Step::Kind kind, const SdoWrite& sdo);
  Status fail(const Fault& fault);

  Transmitter& tx_;
  SdoClient& sdo_;
  uint8_t node_;
  std::array<Step, kMaxSteps> steps_{};
  std::size_t size_ = 0;
  bool too_long_ = false;
  std::size_t at_ = 0;
  Status status_ = Status::kIdle;
  Fault fault_;
  uint32_t refused_value_ = 0;
  std::optional<int32_t> position_;
};

}  // namespace edgegrasp::hal::canopen
