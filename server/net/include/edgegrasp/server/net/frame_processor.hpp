#pragma once
// What a session hands its frames to (the batcher + inference in the app, a fake in net tests).
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>

#include "edgegrasp/protocol/error_code.hpp"
#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::server::net {

using Clock = std::chrono::steady_clock;

// One frame handed from a session to the processor: it owns the frame's bytes (copied once out
// of the session's read buffer) for as long as the frame waits and runs.
struct FrameJob {
  std::uint64_t session_id = 0;  // latest-wins key: one waiting frame per connection
  std::string device;
  std::uint32_t seq = 0;
  std::uint64_t model_id = 0;
  protocol::Frame frame;
  Clock::time_point received{};
};

struct FrameOutcome {
  enum class Status {
    kDone,     // grasps valid
    kDropped,  // superseded by a newer frame of the same session before it ran (latest wins)
    kExpired,  // waited longer than the staleness deadline; not run (SPEC.md §8.7)
    kFailed,   // the frame could not be processed; `error` says why
  };
  Status status = Status::kDone;
  protocol::Grasps grasps;  // frame_seq and the three times filled by the processor
  protocol::ErrorCode error = protocol::ErrorCode::kOk;
  std::string detail;
};

class FrameProcessor {
 public:
  virtual ~FrameProcessor() = default;
  // Takes the frame; calls `done` exactly once, from any thread, with its outcome. Must not
  // call `done` inline before returning (sessions rely on that to keep their strand order).
  virtual void submit(FrameJob job, std::function<void(FrameOutcome)> done) = 0;
};

}  // namespace edgegrasp::server::net
