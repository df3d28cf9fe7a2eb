// server/http/audio_type.hpp: audio media types and the magic bytes that tell them.
#include "server/http/audio_type.hpp"

#include <gtest/gtest.h>

namespace server::http {
namespace {

TEST(AudioType, ContentTypesToTheirCanonicalType) {
  EXPECT_EQ(canonical_audio_type("audio/mpeg"), "audio/mpeg");
  EXPECT_EQ(canonical_audio_type("Audio/MP3; foo=bar"), "audio/mpeg");
  EXPECT_EQ(canonical_audio_type(" audio/x-wav "), "audio/wav");
  EXPECT_EQ(canonical_audio_type("audio/x-m4a"), "audio/mp4");
  EXPECT_EQ(canonical_audio_type("application/ogg"), "audio/ogg");
  EXPECT_FALSE(canonical_audio_type("audio/midi"));
  EXPECT_FALSE(canonical_audio_type("text/plain"));
  EXPECT_FALSE(canonical_audio_type(""));
}

TEST(AudioType, MagicBytes) {
  using namespace std::string_literals;
  EXPECT_EQ(sniff_audio("ID3\x04"s), "audio/mpeg");
  EXPECT_EQ(sniff_audio("\xFF\xFB\x90\x64"s), "audio/mpeg");    // MPEG-1 layer III, 128 kbit/s
  EXPECT_EQ(sniff_audio("\xFF\xF1\x50\x80"s), "audio/aac");     // ADTS: layer 0
  EXPECT_FALSE(sniff_audio("\xFF\xFB\xF0\x64"s));                // bitrate index 15: no frame
  EXPECT_FALSE(sniff_audio("\xFF\xEB\x90\x64"s));                // version "reserved"
  EXPECT_EQ(sniff_audio("\0\0\0\x18" "ftypmp42"s), "audio/mp4");
  EXPECT_EQ(sniff_audio("OggS\0"s), "audio/ogg");
  EXPECT_EQ(sniff_audio("RIFF\x24\0\0\0WAVEfmt "s), "audio/wav");
  EXPECT_FALSE(sniff_audio("RIFF\x24\0\0\0AVI LIST"s));          // RIFF, but a video
  EXPECT_EQ(sniff_audio("fLaC\0\0\0\x22"s), "audio/flac");
  EXPECT_EQ(sniff_audio("\x1A\x45\xDF\xA3\x9F\x42\x82\x84webm"s), "audio/webm");
  EXPECT_FALSE(sniff_audio("\x1A\x45\xDF\xA3\x9F\x42\x82\x88matroska"s));
  EXPECT_FALSE(sniff_audio("<html>"));
  EXPECT_FALSE(sniff_audio(""));
  EXPECT_FALSE(sniff_audio("ID"));
}

TEST(AudioType, DeclaredAndSniffedMustAgree) {
  using namespace std::string_literals;
  EXPECT_TRUE(audio_type_matches("audio/wav", "RIFF\x24\0\0\0WAVE"s));
  EXPECT_FALSE(audio_type_matches("audio/ogg", "RIFF\x24\0\0\0WAVE"s));
  EXPECT_TRUE(audio_type_matches("audio/aac", "ID3\x04"s));  // a tag before ADTS
  EXPECT_FALSE(audio_type_matches("audio/aac", "\xFF\xFB\x90\x64"s));  // MP3 frames
  EXPECT_FALSE(audio_type_matches("audio/mpeg", "nothing"));
  EXPECT_EQ(describe_bytes("<!do"), "3C 21 64 6F");
  EXPECT_EQ(describe_bytes(""), "none");
}

}  // namespace
}  // namespace server::http
