// The HTTP routing of the rehearsal service: a request target in, the route and its parameters
// out. Pure (no I/O, no Beast), so that it is fuzzed on its own (tests/fuzz/http_routes_fuzz.cpp).
//
// Contract:
//  - match() accepts any bytes as method and target and never throws; a target that is not an
//    origin-form path ("/..."), has bad percent escapes, or decodes to a NUL, a backslash, a
//    "." / ".." segment or a hidden ("."-prefixed) segment of a static path gives not_found or
//    bad_request, never a path outside the viewer folder.
//  - Path parameters (score and room ids) match kIdPattern: 1..64 bytes of [A-Za-z0-9._-], not
//    starting with '.'. A path that is a route's but for an id breaking the pattern is
//    bad_request (not not_found).
//  - Every route is a row of routes(); a query key that its row does not list is bad_request
//    (the viewer's static files take any query).
//  - HEAD is answered wherever GET is (RFC 9110 §9.3.2: the GET's headers, no body); the match
//    is the GET row's. OPTIONS on any known path is Route::options with `allow` set (CORS
//    preflights are answered there). `allow` lists GET with HEAD, and OPTIONS. route_table() lists every (method, OpenAPI
//    path template) of the table; tests compare it with server/http/openapi.json.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace server::http {

enum class Route {
  not_found,           // no such resource
  method_not_allowed,  // the path exists, not with this method (see Match::allow)
  options,             // OPTIONS on a path that exists (see Match::allow)
  bad_request,         // the target is malformed (bad escape, not origin-form, bad query)
  livez,
  readyz,
  metrics,
  openapi,
  scores_list,
  scores_create,
  score_get,
  score_put,
  score_delete,
  score_poses,
  score_notation,  // GET /api/scores/{id}/notation: the key poses' notation
  score_export_glb,
  score_export_bvh,
  avatar,  // GET /api/avatar.glb: the default dancer the viewer draws
  rooms_list,
  rooms_create,
  room_get,
  room_delete,
  room_socket,  // GET /ws/rooms/{id}, a WebSocket upgrade
  score_music_get,     // GET/HEAD /api/scores/{id}/music: the score's recording
  score_music_put,     // PUT /api/scores/{id}/music
  score_music_delete,  // DELETE /api/scores/{id}/music
  score_alignment_get,  // GET /api/scores/{id}/music/alignment: the score's music statements
  score_alignment_put,  // PUT /api/scores/{id}/music/alignment: a revision with new ones
  avatars_list,   // GET /api/avatars: the stored avatars
  avatars_create,  // POST /api/avatars: upload a humanoid (GLB, VRM or embedded glTF)
  avatar_get,     // GET/HEAD /api/avatars/{id}: its GLB
  avatar_delete,  // DELETE /api/avatars/{id}
  static_file,  // GET/HEAD of the viewer's files (Match::file)
};

inline constexpr std::size_t kMaxIdBytes = 64;
inline constexpr std::size_t kMaxTargetBytes = 4096;  // longer targets: bad_request
inline constexpr std::size_t kMaxQueryParams = 16;

// Query parameters in order of appearance, percent-decoded ('+' is a space).
struct Query {
  std::vector<std::pair<std::string, std::string>> params;
  // The value of `key`; nullopt when absent. A key given twice makes the whole query invalid
  // (match() reports bad_request), so there is at most one.
  std::optional<std::string> get(std::string_view key) const;
};

// One row of the routing table: everything the service knows about a route in one place. The
// router matches on it, the HTTP session reads its body limit and whether it is answered on the
// I/O thread, route_table() and the OpenAPI check are made from it.
struct RouteSpec {
  std::string_view method;  // "GET"
  std::string_view path;    // OpenAPI template, "{id}" for an id segment (kIdPattern)
  Route route;
  bool score_body = false;     // the body is a score (kMaxScoreBody), else kMaxOtherBody
  std::string_view query = {};  // the query keys it takes, comma-separated; others: bad_request
  bool answered_inline = false;  // cheap and non-blocking: answered on the I/O thread
  bool music_body = false;       // the body is a recording (kMaxMusicBody)
  bool avatar_body = false;      // the body is an avatar (kMaxAvatarBody)
};

// The table, in the order the OpenAPI document lists the routes.
const std::vector<RouteSpec>& routes();

struct Match {
  Route route = Route::not_found;
  const RouteSpec* spec = nullptr;  // the table row, for every route but static_file and errors
  std::string id;     // the {id} of the path, when the route has one
  std::string file;   // static_file: path relative to the viewer folder, '/'-separated, safe
  std::string allow;  // method_not_allowed, options: the Allow value ("GET, HEAD, PUT, OPTIONS")
  Query query;
  std::string error;  // bad_request: why, in English
};

Match match(std::string_view method, std::string_view target);

bool valid_id(std::string_view id) noexcept;

// Decodes %XX escapes (and '+' as space when `plus_is_space`); nullopt on a bad escape.
std::optional<std::string> percent_decode(std::string_view s, bool plus_is_space);

struct RouteEntry {
  std::string_view method;  // "GET"
  std::string_view path;    // OpenAPI template: "/api/scores/{id}"
};
const std::vector<RouteEntry>& route_table();

// The MIME type for a static file name by its extension ("application/octet-stream" if unknown).
std::string_view mime_type(std::string_view file_name) noexcept;

}  // namespace server::http
