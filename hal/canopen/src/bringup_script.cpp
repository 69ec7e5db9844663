#include "edgegrasp/hal/canopen/bringup_script.hpp"

#include <chrono>

#include "edgegrasp/hal/canopen/cia402.hpp"
#include "edgegrasp/hal/canopen/nmt.hpp"

namespace edgegrasp::hal::canopen {

BringUpScript::BringUpScript(Transmitter& tx, SdoClient& sdo, const GripperConfig& config,
                             const PdoConfig& rpdo, const PdoConfig& tpdo)
    : tx_(tx), sdo_(sdo), node_(config.node_id) {
  using K = Step::Kind;
  add(K::kReadDeviceType, {cia402::kDeviceType, 0, 0, 0});
  const auto hb_ms = std::chrono::duration_cast<std::chrono::milliseconds>(config.heartbeat_period);
  add(K::kWrite, {cia402::kHeartbeatTime, 0, static_cast<uint32_t>(hb_ms.count()), 2});
  for (const SdoWrite& w : pdo_configuration(rpdo)) add(K::kWrite, w);
  for (const SdoWrite& w : pdo_configuration(tpdo)) add(K::kWrite, w);
  add(K::kWrite, {cia402::kModesOfOperation, 0, 1, 1});
  add(K::kReadMode, {cia402::kModesDisplay, 0, 0, 0});
  add(K::kWrite, {cia402::kProfileVelocity, 0, config.velocity_counts_per_s(), 4});
  add(K::kReadPosition, {cia402::kPositionActual, 0, 0, 0});
}

void BringUpScript::add(Step::Kind kind, const SdoWrite& sdo) {
  if (size_ == steps_.size()) {
    too_long_ = true;
    return;
  }
  steps_[size_++] = {kind, sdo};
}

BringUpScript::Status BringUpScript::begin(TimePoint now) {
  at_ = 0;
  position_.reset();
  fault_ = {};
  status_ = Status::kRunning;
  if (too_long_)
    return fail({.error = Error::kInvalidConfig, .kind = GripperFault::kConfiguration});
  return step(now);
}

BringUpScript::Status BringUpScript::fail(const Fault& fault) {
  fault_ = fault;
  status_ = Status::kFailed;
  return status_;
}

BringUpScript::Status BringUpScript::step(TimePoint now) {
  using K = Step::Kind;
  if (status_ != Status::kRunning) return status_;
  if (sdo_.status() == SdoClient::Status::kBusy) return status_;
  if (sdo_.status() == SdoClient::Status::kFailed) {
    const Error e = sdo_.error();
    sdo_.clear();
    return fail(sdo_fault(e, true));
  }
  if (sdo_.status() == SdoClient::Status::kDone) {
    const Step& done = steps_[at_];
    const uint32_t value = sdo_.value();
    sdo_.clear();
    if (done.kind == K::kReadDeviceType && (value & 0xFFFFU) != cia402::kProfile402) {
      refused_value_ = value;
      return fail({.error = Error::kWrongDeviceType,
                   .kind = GripperFault::kConfiguration,
                   .needs_bringup = true});
    }
    // Ours: stop its PDOs while the mapping changes (CiA 301 allows PDO remapping only with the
    // PDO invalid; pre-operational also stops a running node acting on stale RPDOs).
    if (done.kind == K::kReadDeviceType &&
        !tx_.send(nmt_frame(NmtCommand::kEnterPreOperational, node_))) {
      return fail({.error = Error::kBusError, .kind = GripperFault::kCommunicationLost});
    }
    if (done.kind == K::kReadMode &&
        static_cast<int8_t>(value & 0xFFU) != cia402::kModeProfilePosition) {
      refused_value_ = value;
      return fail({.error = Error::kModeNotAccepted,
                   .kind = GripperFault::kConfiguration,
                   .needs_bringup = true});
    }
    if (done.kind == K::kReadPosition) position_ = static_cast<int32_t>(value);
    ++at_;
  }
  if (at_ < size_) {
    const Step& next = steps_[at_];
    const Error e = next.kind == K::kWrite ? sdo_.download(next.sdo.index, next.sdo.sub,
                                                           next.sdo.value, next.sdo.size, now)
                                           : sdo_.upload(next.sdo.index, next.sdo.sub, now);
    if (e != Error::kNone) return fail({.error = e, .kind = GripperFault::kCommunicationLost});
    return status_;
  }
  if (!tx_.send(nmt_frame(NmtCommand::kStart, node_))) {
    return fail({.error = Error::kBusError, .kind = GripperFault::kCommunicationLost});
  }
  status_ = Status::kDone;
  return status_;
}

}  // namespace edgegrasp::hal::canopen
