#pragma once
// SDO client for expedited transfers (1..4 bytes), CiA 301 §7.2.4. Non-blocking: start a
// transfer, feed it the node's frames from the control loop, poll it for the timeout.
//
// An abort from the server ends the running transfer even when its index:sub differs from the
// request's (kSdoAbort, not a timeout): CiA 301 has one transfer per SDO channel and the server
// aborts the request it received. abort_index()/abort_sub() give what the abort named, which is
// the request's own index:sub for aborts this client sends (timeout, protocol error).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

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
  /// Reads index:sub; the value is available via value() once status() is kDone. A segmented
  /// answer is a protocol error here (the driver reads numbers only).
  Error upload(uint16_t index, uint8_t sub, TimePoint now);
  /// Reads index:sub, expedited or segmented (CiA 301 §7.2.4.3.5, up to kMaxData bytes, e.g. a
  /// VISIBLE_STRING); the bytes are in data() once kDone. The timeout covers the whole transfer.
  Error upload_segmented(uint16_t index, uint8_t sub, TimePoint now);
  static constexpr std::size_t kMaxData = 255;

  /// Offers a received frame; true if it was this client's response (consumed).
  bool on_frame(const CanFrame& frame);
  /// Expires the running transfer after the timeout (sending abort 0x05040000).
  void poll(TimePoint now);

  Status status() const { return status_; }
  Error error() const { return error_; }
  uint32_t abort_code() const { return abort_code_; }
  /// The index:sub the last abort named (the server's, or ours for aborts we sent).
  uint16_t abort_index() const { return abort_index_; }
  uint8_t abort_sub() const { return abort_sub_; }
  /// The index:sub of the running or last transfer.
  uint16_t index() const { return index_; }
  uint8_t sub() const { return sub_; }
  uint32_t value() const { return value_; }
  uint8_t value_size() const { return value_size_; }
  /// The bytes of the last upload (expedited: value_size() bytes; segmented: all segments).
  std::span<const uint8_t> data() const { return {data_.data(), data_size_}; }
  /// True when the last upload_segmented() was answered segmented.
  bool segmented() const { return segmented_; }
  /// Returns a finished client to kIdle.
  void clear() {
    if (status_ != Status::kBusy) status_ = Status::kIdle;
  }

 private:
  void fail(Error error, uint32_t abort_code, bool send_abort);
  bool on_segment(const CanFrame& frame);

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
  uint16_t abort_index_ = 0;
  uint8_t abort_sub_ = 0;
  uint32_t value_ = 0;
  uint8_t value_size_ = 0;
  // Segmented upload state.
  bool allow_segmented_ = false;
  bool segmented_ = false;
  bool toggle_ = false;
  uint32_t expected_size_ = 0;  ///< 0: not indicated
  std::array<uint8_t, kMaxData> data_{};
  std::size_t data_size_ = 0;
};

}  // namespace edgegrasp::hal::canopen
