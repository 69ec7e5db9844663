#include "edgegrasp/hal/canopen/sdo_client.hpp"

#include "edgegrasp/hal/canopen/protocol.hpp"

namespace edgegrasp::hal::canopen {
namespace {

CanFrame request(uint8_t node, uint8_t command, uint16_t index, uint8_t sub, uint32_t data) {
  CanFrame frame = CanFrame::make(kCobSdoRx + node, {command, 0, 0, sub, 0, 0, 0, 0});
  put_u16(frame.data, 1, index);
  put_u32(frame.data, 4, data);
  return frame;
}

}  // namespace

Error SdoClient::download(uint16_t index, uint8_t sub, uint32_t value, uint8_t size,
                          TimePoint now) {
  if (status_ == Status::kBusy) return Error::kBusy;
  if (size < 1 || size > 4) return Error::kInvalidArgument;
  // Unused bytes of an expedited download are sent as zero.
  const uint32_t masked = size == 4 ? value : value & ((1U << (8U * size)) - 1U);
  if (!tx_.send(request(node_, sdo_download_command(size), index, sub, masked)))
    return Error::kBusError;
  status_ = Status::kBusy;
  uploading_ = false;
  allow_segmented_ = false;
  segmented_ = false;
  index_ = index;
  sub_ = sub;
  deadline_ = now + timeout_;
  error_ = Error::kNone;
  abort_code_ = 0;
  abort_index_ = index;
  abort_sub_ = sub;
  return Error::kNone;
}

Error SdoClient::upload(uint16_t index, uint8_t sub, TimePoint now) {
  if (status_ == Status::kBusy) return Error::kBusy;
  if (!tx_.send(request(node_, kSdoUploadRequest, index, sub, 0))) return Error::kBusError;
  status_ = Status::kBusy;
  uploading_ = true;
  index_ = index;
  sub_ = sub;
  deadline_ = now + timeout_;
  error_ = Error::kNone;
  abort_code_ = 0;
  abort_index_ = index;
  abort_sub_ = sub;
  value_ = 0;
  value_size_ = 0;
  allow_segmented_ = false;
  segmented_ = false;
  data_size_ = 0;
  return Error::kNone;
}

Error SdoClient::upload_segmented(uint16_t index, uint8_t sub, TimePoint now) {
  const Error e = upload(index, sub, now);
  if (e == Error::kNone) allow_segmented_ = true;
  return e;
}

bool SdoClient::on_segment(const CanFrame& frame) {
  const uint8_t cs = frame.data[0];
  if ((cs & 0xE0) != 0x00) {
    fail(Error::kSdoProtocol, kAbortCommand, true);
    return true;
  }
  if (((cs & 0x10) != 0) != toggle_) {
    fail(Error::kSdoProtocol, kAbortToggle, true);
    return true;
  }
  const std::size_t n = 7U - ((cs >> 1) & 0x07U);  // bytes in this segment
  if (data_size_ + n > data_.size()) {
    fail(Error::kSdoProtocol, kAbortOutOfMemory, true);
    return true;
  }
  for (std::size_t i = 0; i < n; ++i) data_[data_size_ + i] = frame.data[1 + i];
  data_size_ += n;
  if ((cs & 0x01) == 0) {  // more to come
    toggle_ = !toggle_;
    if (!tx_.send(request(node_, static_cast<uint8_t>(0x60 | (toggle_ ? 0x10 : 0)), 0, 0, 0)))
      fail(Error::kBusError, kAbortGeneral, false);
    return true;
  }
  if (expected_size_ != 0 && data_size_ != expected_size_) {
    fail(Error::kSdoProtocol, kAbortLength, true);
    return true;
  }
  status_ = Status::kDone;
  return true;
}

bool SdoClient::on_frame(const CanFrame& frame) {
  if (frame.error() || frame.remote() || frame.extended() || frame.id != kCobSdoTx + node_)
    return false;
  if (status_ != Status::kBusy) return true;  // a late or unsolicited response: consumed, ignored
  if (frame.len != 8) {
    fail(Error::kSdoProtocol, kAbortCommand, true);
    return true;
  }
  const uint8_t cs = frame.data[0];
  const uint16_t index = get_u16(frame.data, 1);
  const uint8_t sub = frame.data[3];
  if (cs == kSdoAbort) {
    // Any abort on our server's COB-ID ends the transfer, whatever index it names: the server
    // answers the request it received (one transfer at a time per SDO channel, CiA 301 §7.2.4.3),
    // so a mismatch means it parsed our request differently, not that an answer is still coming.
    // The named index is kept for the report; no abort is sent back to an abort.
    abort_index_ = index;
    abort_sub_ = sub;
    fail(Error::kSdoAbort, get_u32(frame.data, 4), false);
    return true;
  }
  if (segmented_) return on_segment(frame);  // bytes 1..7 are data, not index:sub
  if (index != index_ || sub != sub_) {
    fail(Error::kSdoProtocol, kAbortCommand, true);
    return true;
  }
  if (!uploading_) {
    if (cs == kSdoDownloadResponse) {
      status_ = Status::kDone;
    } else {
      fail(Error::kSdoProtocol, kAbortCommand, true);
    }
    return true;
  }
  // Upload response: scs = 2 (0x40), e = bit 1, s = bit 0, n = bits 3..2 when e and s.
  if ((cs & 0xE0) == 0x40 && (cs & 0x02) == 0 && allow_segmented_) {
    // Segmented upload initiate: s = bit 0 says bytes 4..7 hold the size.
    segmented_ = true;
    toggle_ = false;
    expected_size_ = (cs & 0x01) != 0 ? get_u32(frame.data, 4) : 0;
    if (expected_size_ > data_.size()) {
      fail(Error::kSdoProtocol, kAbortOutOfMemory, true);
      return true;
    }
    if (!tx_.send(request(node_, 0x60, 0, 0, 0))) fail(Error::kBusError, kAbortGeneral, false);
    return true;
  }
  if ((cs & 0xE0) != 0x40 || (cs & 0x02) == 0) {
    fail(Error::kSdoProtocol, kAbortCommand, true);  // segmented transfer: not supported here
    return true;
  }
  value_size_ = (cs & 0x01) != 0 ? static_cast<uint8_t>(4 - ((cs >> 2) & 0x03)) : 4;
  value_ = get_u32(frame.data, 4);
  if (value_size_ < 4) value_ &= (1U << (8U * value_size_)) - 1U;
  for (std::size_t i = 0; i < value_size_; ++i) data_[i] = frame.data[4 + i];
  data_size_ = value_size_;
  status_ = Status::kDone;
  return true;
}

void SdoClient::poll(TimePoint now) {
  if (status_ == Status::kBusy && now >= deadline_) fail(Error::kSdoTimeout, kAbortTimeout, true);
}

void SdoClient::fail(Error error, uint32_t abort_code, bool send_abort) {
  status_ = Status::kFailed;
  error_ = error;
  abort_code_ = abort_code;
  if (send_abort) (void)tx_.send(request(node_, kSdoAbort, index_, sub_, abort_code));
}

}  // namespace edgegrasp::hal::canopen
