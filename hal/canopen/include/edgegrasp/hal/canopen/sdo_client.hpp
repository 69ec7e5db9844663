#pragma once
// SDO client for expedited transfers (1..4 bytes), CiA 301 §7.2.4. Non-blocking: start a
// transfer, feed it the node's frames from the control loop, poll it for the timeout.
#include <cstdint>

#include "edgegrasp/hal/can_frame.hpp"
#include "edgegrasp/hal/canopen/error.hpp"
#include "edgegrasp/hal/canopen/transmitter.hpp"
#include "edgegrasp/hal/clock.hpp"

namespace edgegrasp::hal::canopen {

class SdoClient {
 public:
  enum class Status : uint8_t { kIdle, kBusy, kDone, kFailed };

  SdoClient(Transmitter& tx, uint8_t node, Duration timeout)
      : tx_(tx), node_(node), timeout_(timeout) {}

  /// Writes `size` (1..4) little-endian bytes of `value` to index:sub. kBusy if one is running.
  Error download(uint16_t index, uint8_t sub, uint32_t value, uint8_t size, TimePoint now);
  /// Reads index:sub; the value is available via value() once status() is kDone.
  Error upload(uint16_t index, uint8_t sub, TimePoint now);

  /// Offers a received frame; true if it was this client's response (consumed).
  bool on_frame(const CanFrame& frame);
  /// Expires the running transfer after the timeout (sending abort 0x05040000).
  void poll(TimePoint now);

  Status status() const { return status_; }
  Error error() const { return error_; }
  uint32_t abort_code() const { return abort_code_; }
  uint32_t value() const { return value_; }
  uint8_t value_size() const { return value_size_; }
  /// Returns a finished client to kIdle.
  void clear() {
    if (status_ != Status::kBusy) status_ = Status::kIdle;
  }

 private:
  void fail(Error error, uint32_t abort_code, bool send_abort);

  Transmitter& tx_;
  uint8_t node_;
  Duration timeout_;
  Status status_ = Status::kIdle;
  bool uploading_ = false;
  uint16_t index_ = 0;
  uint8_t sub_ = 0;
  TimePoint deadline_{};
  Error error_ = Error::kNone;
  uint32_t abort_code_ = 0;
  uint32_t value_ = 0;
  uint8_t value_size_ = 0;
};

}  // namespace edgegrasp::hal::canopen
