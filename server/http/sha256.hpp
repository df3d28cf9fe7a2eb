// SHA-256 (FIPS 180-4) and Base64 (RFC 4648), for the Content-Security-Policy hash of the
// viewer page's inline import map. Pure, no allocation beyond the returned string.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace server::http {

std::array<std::uint8_t, 32> sha256(std::string_view data) noexcept;

// Standard alphabet with '=' padding.
std::string base64(const std::uint8_t* data, std::size_t size);

}  // namespace server::http
