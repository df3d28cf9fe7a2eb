// The HTTP routing of the rehearsal service: a request target in, the route and its parameters
// out. Pure (no I/O, no Beast), so that it is fuzzed on its own (tests/fuzz/http_routes_fuzz.cpp).
//
// Contract:
//  - match() accepts any bytes as method and target and never throws; a target that is not an
//    origin-form path ("/..."), has bad percent escapes, or decodes to a NUL, a backslash, a
//    "." / ".." segment or a hidden ("."-prefixed) segment of a static path gives not_found or
//    bad_request, never a path outside the viewer folder.
//  - Path parameters (score and room ids) match kIdPattern: 1..64 bytes of [A-Za-z0-9._-], not
//    starting with '.'.
//  - route_table() lists every (method, OpenAPI path template) the router answers other than
//    the static viewer files; tests compare it with server/http/openapi.json.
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
  score_export_glb,
  score_export_bvh,
  avatar,  // GET /api/avatar.glb: the default dancer the viewer draws
  rooms_list,
  rooms_create,
  room_get,
  room_delete,
  room_socket,  // GET /ws/rooms/{id}, a WebSocket upgrade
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

struct Match {
  Route route = Route::not_found;
  std::string id;     // the {id} of the path, when the route has one
  std::string file;   // static_file: path relative to the viewer folder, '/'-separated, safe
  std::string allow;  // method_not_allowed: the Allow header value ("GET, PUT, DELETE")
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
