// The JSON messages of the room WebSocket (proto/README.md, "JSON messages"):
//  - server -> client: hello (on join), state (after every change), error;
//  - client -> server: control messages, parsed strictly by parse_control.
//
// Contract:
//  - The builders take plain structs and return compact JSON text (UTF-8). Numbers must be
//    finite (a NaN would be written as null); strings must be valid UTF-8 (invalid bytes are
//    replaced by U+FFFD rather than throwing).
//  - parse_control never throws and never aborts: every input, however hostile, gives either a
//    Control or an Error with a code from the README's table. It also returns the message's
//    `id` when one was readable, so that even an error reply can echo it.
// Units: times in seconds of score time (tempo factor 1), tick rate in Hz, offsets in metres,
// microsecond timestamps of CLOCK_REALTIME since the Unix epoch.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace proto {

// ---- shared ------------------------------------------------------------------------------

// A client's request id, echoed verbatim in the reply: a string of 1..64 bytes or an integer in
// [0, 2^53 - 1] (exact in JavaScript). monostate: the message had none.
using ClientId = std::variant<std::monostate, std::int64_t, std::string>;

inline constexpr std::size_t kMaxControlBytes = 8192;  // larger messages: close 1009
inline constexpr std::size_t kMaxIdBytes = 64;         // client ids and dancer ids
inline constexpr double kMinTempo = 0.25, kMaxTempo = 1.5;

// Application error codes (README.md, "Error codes"). The 4000-4099 codes travel in error
// messages; 4100-4199 are WebSocket close codes.
enum class ErrorCode : int {
  bad_message = 4000,     // not JSON, not an object, missing field, contradictory fields
  unknown_type = 4001,    // `type` is not a control message type
  unknown_field = 4002,   // a field this type does not have
  wrong_type = 4003,      // a field of the wrong JSON type
  out_of_range = 4004,    // a number outside its range, non-finite, a string too long
  not_conductor = 4005,   // a viewer sent a control message
  rate_limited = 4006,    // too many messages; this one was dropped
  unknown_dancer = 4007,  // `choose` names a dancer the room does not have
  internal = 4008,        // the server failed to apply a valid message
  // Close codes.
  room_closed = 4100,          // the room ended (score deleted, room expired)
  room_full = 4101,            // the room has its maximum number of clients
  unsupported_version = 4102,  // (client -> server) the hello's protocol is not supported
  too_slow = 4103,             // the client did not read its messages fast enough
};

// Stable snake_case name ("not_conductor"); "unknown" for a value not in the enum.
std::string_view error_name(ErrorCode c) noexcept;

struct Error {
  ErrorCode code = ErrorCode::bad_message;
  std::string message;  // for humans, English; names the offending field
};

// ---- room state ------------------------------------------------------------------------

struct LoopRange {
  int from_bar = 1;  // first bar, 1-based
  int to_bar = 1;    // last bar, inclusive; from_bar <= to_bar
  bool operator==(const LoopRange&) const = default;
};

// Laban effort factors overriding the score's; nullopt: no override for that factor.
struct EffortOverride {
  std::optional<double> weight, time, space;  // each in [-1, 1]
  bool operator==(const EffortOverride&) const = default;
};

// Which tablets of the room play its music (or the metronome) aloud by default: every one, the
// conductor's only (the one on the studio's speakers, typically), or none. Each tablet's own
// Sound switch overrides it on that tablet (web-viewer/README.md, "Music").
enum class Aloud { conductor, all, none };

std::string_view aloud_name(Aloud a) noexcept;  // "conductor" | "all" | "none"
std::optional<Aloud> aloud_from_name(std::string_view name) noexcept;

struct RoomState {
  std::uint64_t seq = 0;    // increases by 1 with every change of the state
  std::uint64_t at_us = 0;  // CLOCK_REALTIME (us) at which `time` was taken
  bool playing = false;
  double time = 0.0;   // score time, seconds, at at_us; advances at `tempo` s per s when playing
  double tempo = 1.0;  // [kMinTempo, kMaxTempo]
  std::optional<LoopRange> loop;
  EffortOverride effort;
  std::vector<std::string> dancers;  // chosen dancers (ids), in the hello's dancers order
  Aloud music_aloud = Aloud::conductor;
};

// ---- hello -----------------------------------------------------------------------------

struct Joint {
  std::string name;                // VRM humanoid bone name
  int parent = -1;                 // index of the parent joint (< own index), -1 for the root
  std::array<double, 3> offset{};  // rest translation from the parent, metres (root: from origin)
};

struct Dancer {
  std::string id;                 // as in the score ("A"); 1..64 bytes
  std::string name;               // display name
  std::vector<double> key_times;  // times of this dancer's key poses, seconds, ascending
};

struct Bar {
  int number = 1;         // 1-based, consecutive
  double start = 0.0;     // seconds
  double duration = 0.0;  // seconds
  int counts = 1;         // counts in the bar; count c (1 <= c < counts + 1) starts at
                          // start + (c - 1) * duration / counts
};

struct ScoreRef {
  std::string id;
  int revision = 1;
  std::string title;
};

enum class Role { conductor, viewer };

// The recording the room's score is danced to (PUT /api/scores/{id}/music).
struct MusicRef {
  std::string url;           // GET it (relative to the page); revalidate with If-None-Match
  std::string etag;          // the recording's strong ETag
  std::string content_type;  // audio/mpeg, audio/ogg, ...
  std::uint64_t bytes = 0;
};

struct Hello {
  std::string room;
  ScoreRef score;
  Role role = Role::viewer;
  double tick_rate = 60.0;  // frames per second the room sends, Hz
  std::string avatar_url;   // URL (may be relative to the page) of the avatar model; empty: none
  std::vector<Joint> skeleton;  // the frames' joint order
  std::vector<Dancer> dancers;  // the frames' dancer indices index this
  double duration = 0.0;        // length of the score, seconds
  std::vector<Bar> bars;
  std::optional<MusicRef> music;  // none: the score has no recording
  // recording time = score time + music_offset (the score's `music at` statement, seconds):
  // the bars' times already follow the recording's markers
  double music_offset = 0.0;
  RoomState state;
};

std::string_view role_name(Role r) noexcept;  // "conductor" | "viewer"

// ---- server -> client builders -----------------------------------------------------------

std::string hello_json(const Hello& h);
// {"type": "music", "music": {...} | null}: the room's recording changed (hello's `music`).
std::string music_json(const std::optional<MusicRef>& music, double offset);
// `reply_to`: the id of the control message that caused the change, for its sender's copy.
std::string state_json(const RoomState& s, const ClientId& reply_to = {});
std::string error_json(const Error& e, const ClientId& reply_to = {});

// ---- client -> server control messages ---------------------------------------------------

struct Play {};
struct Pause {};
struct Seek {
  std::optional<double> time;  // seconds >= 0; or:
  int bar = 0;                 // >= 1 (when time is nullopt)
  double count = 1.0;          // >= 1, default 1
};
struct Tempo {
  double factor = 1.0;
};
struct Loop {
  std::optional<LoopRange> range;  // nullopt: loop off
};
struct Effort {
  EffortOverride effort;
};
struct Choose {
  std::vector<std::string> ids;  // unique, at most kMaxFrameDancers (255)
};
struct MusicAloud {
  Aloud tablets = Aloud::conductor;
};

using ControlBody = std::variant<Play, Pause, Seek, Tempo, Loop, Effort, Choose, MusicAloud>;

// A visitor made of one lambda per message: std::visit(Exhaustive{[](const Play&) {...}, ...},
// body). Used wherever a control message is handled, so that a message added to ControlBody
// fails to build at every place that does not handle it.
template <class... F>
struct Exhaustive : F... {
  using F::operator()...;
};
template <class... F>
Exhaustive(F...) -> Exhaustive<F...>;

struct Control {
  ClientId id;
  ControlBody body;
};

// The message's type name ("seek").
std::string_view control_type(const ControlBody& b) noexcept;

// A control message in canonical form (fields in a fixed order, defaults written out: a seek by
// bar always has its count, an effort always has its three factors), as a client would send it.
std::string control_json(const Control& c);

struct ParseResult {
  std::optional<Control> control;  // set on success
  Error error;                     // meaningful when !control
  ClientId id;                     // the message's id, when readable (also on errors)
  explicit operator bool() const noexcept { return control.has_value(); }
};

// Parses one text message from a client. Checks everything that does not depend on the room.
ParseResult parse_control(std::string_view text) noexcept;

// Checks a parsed control against the room: seek/loop bars and time within the score, counts
// within the bar, chosen dancers known. nullopt: fine.
std::optional<Error> check_control(const Control& c, std::span<const Bar> bars, double duration,
                                   std::span<const Dancer> dancers);

}  // namespace proto
