// The media types of the recordings a score's music may be (PUT /api/scores/{id}/music), told
// from the bytes themselves. Pure.
//
// Contract:
//  - canonical_audio_type(): a Content-Type value (parameters ignored, any case) to its canonical
//    type: audio/mpeg (also audio/mp3), audio/aac, audio/mp4 (also audio/x-m4a, audio/m4a),
//    audio/ogg (also application/ogg), audio/wav (also audio/wave, audio/x-wav,
//    audio/vnd.wave), audio/flac (also audio/x-flac), audio/webm; nullopt for anything else.
//  - sniff_audio(): the canonical type the first bytes show, nullopt when they are none of:
//      audio/mpeg  "ID3" (an ID3v2 tag) or an MPEG audio frame header (11 sync bits, layer ≠ 0)
//      audio/aac   an ADTS header (12 sync bits, layer 0)
//      audio/mp4   "ftyp" at byte 4 (ISO base media file)
//      audio/ogg   "OggS"
//      audio/wav   "RIFF" at 0 and "WAVE" at 8
//      audio/flac  "fLaC"
//      audio/webm  the EBML magic 1A 45 DF A3 with the document type "webm" in its header
//  - audio_type_matches(): the bytes sniff as the canonical `declared`; an ID3 tag may precede
//    MPEG or ADTS audio, so bytes beginning with "ID3" match audio/aac as well.
//  - describe_bytes(): the first bytes in hex, for error messages ("3C 21 64 6F ...").
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace server::http {

std::optional<std::string> canonical_audio_type(std::string_view content_type);
std::optional<std::string> sniff_audio(std::string_view bytes);
bool audio_type_matches(std::string_view declared, std::string_view bytes);
std::string describe_bytes(std::string_view bytes, std::size_t count = 8);

}  // namespace server::http
