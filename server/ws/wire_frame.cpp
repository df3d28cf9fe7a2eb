#include "server/ws/wire_frame.hpp"

namespace server::ws {

std::size_t binary_header_size(std::size_t payload) noexcept {
  if (payload <= 125) return 2;
  if (payload <= 0xFFFF) return 4;
  return 10;
}

WireFrame WireFrame::binary(std::size_t payload) {
  WireFrame f;
  f.header_ = binary_header_size(payload);
  f.bytes_.resize(f.header_ + payload);
  std::uint8_t* h = f.bytes_.data();
  h[0] = 0x80 | 0x02;  // FIN, opcode 2 (binary), RSV1-3 clear
  if (f.header_ == 2) {
    h[1] = static_cast<std::uint8_t>(payload);  // MASK clear
  } else if (f.header_ == 4) {
    h[1] = 126;
    h[2] = static_cast<std::uint8_t>(payload >> 8);
    h[3] = static_cast<std::uint8_t>(payload);
  } else {
    h[1] = 127;
    for (int i = 0; i < 8; ++i)
      h[2 + i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(payload) >> (56 - 8 * i));
  }
  return f;
}

}  // namespace server::ws
