#include "server/http/audio_type.hpp"

#include "server/http/api.hpp"

#include <array>
#include <cstdio>
#include <utility>

namespace server::http {

namespace {

unsigned char at(std::string_view b, std::size_t i) { return static_cast<unsigned char>(b[i]); }

}  // namespace

std::optional<std::string> canonical_audio_type(std::string_view content_type) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 16> kAliases = {{
      {"audio/mpeg", "audio/mpeg"},   {"audio/mp3", "audio/mpeg"},
      {"audio/aac", "audio/aac"},     {"audio/mp4", "audio/mp4"},
      {"audio/x-m4a", "audio/mp4"},   {"audio/m4a", "audio/mp4"},
      {"audio/ogg", "audio/ogg"},     {"application/ogg", "audio/ogg"},
      {"audio/wav", "audio/wav"},     {"audio/wave", "audio/wav"},
      {"audio/x-wav", "audio/wav"},   {"audio/vnd.wave", "audio/wav"},
      {"audio/flac", "audio/flac"},   {"audio/x-flac", "audio/flac"},
      {"audio/webm", "audio/webm"},   {"audio/x-mpeg", "audio/mpeg"},
  }};
  const std::string t = media_type(content_type);
  for (const auto& [alias, canonical] : kAliases)
    if (alias == t) return std::string(canonical);
  return std::nullopt;
}

std::optional<std::string> sniff_audio(std::string_view b) {
  if (b.size() >= 3 && b.substr(0, 3) == "ID3") return "audio/mpeg";
  if (b.size() >= 4 && b.substr(0, 4) == "OggS") return "audio/ogg";
  if (b.size() >= 4 && b.substr(0, 4) == "fLaC") return "audio/flac";
  if (b.size() >= 12 && b.substr(0, 4) == "RIFF" && b.substr(8, 4) == "WAVE") return "audio/wav";
  if (b.size() >= 8 && b.substr(4, 4) == "ftyp") return "audio/mp4";
  if (b.size() >= 4 && at(b, 0) == 0x1A && at(b, 1) == 0x45 && at(b, 2) == 0xDF &&
      at(b, 3) == 0xA3) {
    // the EBML header's DocType element (0x42 0x82, a size, "webm") is in its first bytes
    const std::string_view head = b.substr(0, 64);
    const std::size_t doc = head.find("\x42\x82");
    if (doc != std::string_view::npos && head.find("webm", doc) != std::string_view::npos)
      return "audio/webm";
    return std::nullopt;
  }
  if (b.size() >= 4 && at(b, 0) == 0xFF && (at(b, 1) & 0xE0) == 0xE0) {
    const unsigned layer = (at(b, 1) >> 1) & 0x3;
    if ((at(b, 1) & 0xF0) == 0xF0 && layer == 0) return "audio/aac";  // ADTS
    const unsigned version = (at(b, 1) >> 3) & 0x3;
    const unsigned bitrate = at(b, 2) >> 4, rate = (at(b, 2) >> 2) & 0x3;
    // a real MPEG audio frame header: known version, layer, bitrate index and sample rate
    if (layer != 0 && version != 1 && bitrate != 0xF && rate != 0x3) return "audio/mpeg";
  }
  return std::nullopt;
}

bool audio_type_matches(std::string_view declared, std::string_view bytes) {
  const auto sniffed = sniff_audio(bytes);
  if (!sniffed) return false;
  if (declared == *sniffed) return true;
  return declared == "audio/aac" && bytes.substr(0, 3) == "ID3";  // an ID3 tag before ADTS
}

std::string describe_bytes(std::string_view bytes, std::size_t count) {
  std::string out;
  for (std::size_t i = 0; i < bytes.size() && i < count; ++i) {
    char hex[4];
    std::snprintf(hex, sizeof hex, "%02X", at(bytes, i));
    if (!out.empty()) out += ' ';
    out += hex;
  }
  return out.empty() ? "none" : out;
}

}  // namespace server::http
