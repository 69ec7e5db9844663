#include "edgegrasp/protocol/messages.hpp"

namespace edgegrasp::protocol {

MessageType type_of(const Message& m) {
  return static_cast<MessageType>(
      static_cast<std::uint8_t>(m.index() + 1));  // variant order == type numbering
}

std::string_view to_string(MessageType t) {
  switch (t) {
    case MessageType::kHello:
      return "HELLO";
    case MessageType::kHelloAck:
      return "HELLO_ACK";
    case MessageType::kFrame:
      return "FRAME";
    case MessageType::kGrasps:
      return "GRASPS";
    case MessageType::kPing:
      return "PING";
    case MessageType::kPong:
      return "PONG";
    case MessageType::kError:
      return "ERROR";
    case MessageType::kBye:
      return "BYE";
  }
  return "UNKNOWN";
}

}  // namespace edgegrasp::protocol
