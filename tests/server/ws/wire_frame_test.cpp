// ws::WireFrame (server/ws/wire_frame.hpp): the RFC 6455 §5.2 header of an unmasked binary frame
// in its shortest length encoding at every boundary, and the payload right after it.
#include "server/ws/wire_frame.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace {

using server::ws::WireFrame;
using server::ws::binary_header_size;

// The payload length a client reads from the header (RFC 6455 §5.2), or -1 when malformed.
long long read_length(std::span<const std::uint8_t> b, std::size_t& header) {
  if (b.size() < 2 || b[0] != 0x82 || (b[1] & 0x80)) return -1;
  const std::uint8_t l = b[1] & 0x7F;
  if (l < 126) {
    header = 2;
    return l;
  }
  if (l == 126) {
    header = 4;
    return b.size() < 4 ? -1 : (b[2] << 8) | b[3];
  }
  header = 10;
  if (b.size() < 10 || (b[2] & 0x80)) return -1;
  unsigned long long n = 0;
  for (int i = 2; i < 10; ++i) n = (n << 8) | b[i];
  return static_cast<long long>(n);
}

TEST(WireFrame, TheShortestLengthEncodingAtEveryBoundary) {
  struct Case {
    std::size_t payload, header;
  };
  for (const Case c : {Case{0, 2}, Case{1, 2}, Case{125, 2}, Case{126, 4}, Case{347, 4},
                       Case{65535, 4}, Case{65536, 10}, Case{70000, 10}}) {
    EXPECT_EQ(binary_header_size(c.payload), c.header) << c.payload;
    WireFrame f = WireFrame::binary(c.payload);
    ASSERT_EQ(f.bytes().size(), c.header + c.payload);
    ASSERT_EQ(f.payload().size(), c.payload);
    std::size_t header = 0;
    EXPECT_EQ(read_length(f.bytes(), header), static_cast<long long>(c.payload)) << c.payload;
    EXPECT_EQ(header, c.header) << c.payload;
  }
}

TEST(WireFrame, ThePayloadFollowsTheHeaderAndTheHeaderStaysIntact) {
  WireFrame f = WireFrame::binary(300);
  for (std::size_t i = 0; i < 300; ++i) f.payload()[i] = static_cast<std::uint8_t>(0xFF - i);
  const auto b = f.bytes();
  EXPECT_EQ(b[0], 0x82);  // FIN, binary, no RSV bit
  EXPECT_EQ(b[1], 126);   // no mask bit
  EXPECT_EQ((b[2] << 8) | b[3], 300);
  for (std::size_t i = 0; i < 300; ++i) EXPECT_EQ(b[4 + i], static_cast<std::uint8_t>(0xFF - i));
}

}  // namespace
