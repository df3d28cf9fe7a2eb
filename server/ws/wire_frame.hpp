// A binary WebSocket message framed once for every socket of a room: the RFC 6455 §5.2 header
// of a server-to-client frame (FIN, opcode 2, no mask, the shortest length encoding) followed by
// the payload, in one buffer, so each socket writes the same bytes with one send().
//
// Contract:
//  - binary(n) allocates header + n bytes once; payload() is the n bytes after the header, to be
//    filled by the caller (proto::encode_frame); bytes() is what goes on the wire, unchanged.
//  - Valid only on a connection without permessage-deflate (the payload is sent as is) and
//    without extensions or RSV bits: the service's sockets negotiate none (server/ws/session.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace server::ws {

// Bytes of the header of an unmasked frame carrying `payload` bytes: 2, 4 or 10.
std::size_t binary_header_size(std::size_t payload) noexcept;

class WireFrame {
 public:
  static WireFrame binary(std::size_t payload);
  std::span<const std::uint8_t> bytes() const { return bytes_; }
  std::span<std::uint8_t> payload() { return std::span(bytes_).subspan(header_); }
  std::span<const std::uint8_t> payload() const { return std::span(bytes_).subspan(header_); }

 private:
  std::vector<std::uint8_t> bytes_;
  std::size_t header_ = 0;
};

}  // namespace server::ws
