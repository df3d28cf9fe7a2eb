// The REST surface of the service (server/README.md, server/http/openapi.json): one request in,
// one response out. Synchronous and blocking (SQLite, compiling scores): the HTTP session runs
// it on the worker pool, never on an I/O thread.
//
// Contract:
//  - Every 4xx/5xx answer is application/problem+json (RFC 9457): type, title, status, detail,
//    plus `errors` [{line, column, message}] for a rejected score (422). `type` is one of the
//    kProblem* URIs below, one per kind of error (documented in openapi.json, Problem), never
//    "about:blank".
//  - HEAD is answered as GET with the same headers (Content-Length too) and no body.
//  - CORS (Fetch standard): a request whose Origin is one of --origin gets
//    Access-Control-Allow-Origin with that origin, Vary: Origin and the exposed headers; an
//    OPTIONS preflight (Origin and Access-Control-Request-Method) from such an origin is 204
//    with the path's methods, the request headers Authorization and Content-Type, and a max age;
//    from any other origin 403. A plain OPTIONS is 204 with Allow.
//  - A 401 carries WWW-Authenticate: Bearer realm="arabesque", plus error="invalid_token"
//    (RFC 6750 §3.1) when a token was given and is not the service's.
//  - A 201 for a score is sent only after the SQLite commit returned.
//  - Writes (POST/PUT/DELETE) need the access token when one is configured, and a browser
//    Origin from the allowlist (or the same origin).
#pragma once

#include <boost/beast/http.hpp>
#include <nlohmann/json_fwd.hpp>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "server/http/router.hpp"
#include "server/service.hpp"

namespace server::http {

namespace bhttp = boost::beast::http;
using Request = bhttp::request<bhttp::string_body>;
using Response = bhttp::response<bhttp::string_body>;

inline constexpr std::size_t kMaxScoreBody = 4u * 1024u * 1024u;  // POST/PUT /api/scores
inline constexpr std::size_t kMaxMusicBody = 64u * 1024u * 1024u;  // PUT /api/scores/{id}/music
inline constexpr std::size_t kMaxAvatarBody = 32u * 1024u * 1024u;  // POST /api/avatars
inline constexpr std::size_t kMaxOtherBody = 64u * 1024u;         // every other request
inline constexpr std::size_t kMaxHeaderBytes = 16u * 1024u;       // request line + headers

// The problem types (RFC 9457 `type`), one per kind of error.
inline constexpr std::string_view kProblemBadRequest = "urn:arabesque:problem:bad-request";
inline constexpr std::string_view kProblemUnauthorized = "urn:arabesque:problem:token-required";
inline constexpr std::string_view kProblemInvalidToken = "urn:arabesque:problem:invalid-token";
inline constexpr std::string_view kProblemForbiddenOrigin = "urn:arabesque:problem:forbidden-origin";
inline constexpr std::string_view kProblemForbiddenHost = "urn:arabesque:problem:forbidden-host";
inline constexpr std::string_view kProblemNotFound = "urn:arabesque:problem:not-found";
inline constexpr std::string_view kProblemNoSuchDancer = "urn:arabesque:problem:no-such-dancer";
inline constexpr std::string_view kProblemMethodNotAllowed =
    "urn:arabesque:problem:method-not-allowed";
inline constexpr std::string_view kProblemTooLarge = "urn:arabesque:problem:too-large";
inline constexpr std::string_view kProblemUnsupportedMediaType =
    "urn:arabesque:problem:unsupported-media-type";
inline constexpr std::string_view kProblemInvalidScore = "urn:arabesque:problem:invalid-score";
inline constexpr std::string_view kProblemInvalidAudio = "urn:arabesque:problem:invalid-audio";
inline constexpr std::string_view kProblemInvalidAvatar = "urn:arabesque:problem:invalid-avatar";
inline constexpr std::string_view kProblemAvatarInUse = "urn:arabesque:problem:avatar-in-use";
inline constexpr std::string_view kProblemExportTooLong = "urn:arabesque:problem:export-too-long";
inline constexpr std::string_view kProblemUpgradeRequired =
    "urn:arabesque:problem:upgrade-required";
inline constexpr std::string_view kProblemHeadersTooLarge =
    "urn:arabesque:problem:headers-too-large";
inline constexpr std::string_view kProblemInternal = "urn:arabesque:problem:internal";
inline constexpr std::string_view kProblemNotImplemented = "urn:arabesque:problem:not-implemented";
inline constexpr std::string_view kProblemUnavailable = "urn:arabesque:problem:unavailable";
inline constexpr std::string_view kProblemExportBusy = "urn:arabesque:problem:export-busy";
inline constexpr std::string_view kProblemStorageFull = "urn:arabesque:problem:storage-full";

// The type of a status whose kind is not named more precisely (400 bad-request, 404 not-found,
// ...; unavailable for any other 5xx, bad-request for any other 4xx).
std::string_view problem_type(unsigned status);

// A problem+json response (RFC 9457). `type` problem_type(status) unless given.
Response problem(unsigned status, std::string_view title, std::string_view detail,
                 unsigned version = 11, bool keep_alive = true, std::string_view type = {});
// problem() in the HTTP version and keep-alive of the request it answers.
Response problem_for(const Request& req, unsigned status, std::string_view title,
                     std::string_view detail, std::string_view type = {});

// A response of `status` in the request's HTTP version and keep-alive, with the Server header;
// body and content type are the caller's.
Response bare_response(unsigned status, const Request& req);
// `j` as application/json, in the request's HTTP version and keep-alive.
Response json_response(unsigned status, const Request& req, const nlohmann::json& j);

// `s` without leading and trailing spaces and tabs (header values, RFC 9110 OWS).
std::string_view trim(std::string_view s);
// A Content-Type value's media type: its parameters dropped, trimmed, lower-cased.
std::string media_type(std::string_view content_type);

// The answer to everything but a WebSocket upgrade. `m` is match(req.method_string(),
// req.target()), routed once by the caller.
Response handle(Service& s, const Request& req, const Match& m);

// Access rules shared with the WebSocket upgrade: a rejection, or nullopt when allowed.
// `write`: the request changes something (needs the token when one is configured).
std::optional<Response> check_access(const Service& s, const Request& req, bool write,
                                     std::string_view query_token = {});

// The body limit of a routed request: kMaxMusicBody where its table row takes a recording,
// kMaxAvatarBody where it takes an avatar, kMaxScoreBody where it takes a score, else
// kMaxOtherBody.
std::size_t body_limit(const Match& m);

// The music routes (server/http/music_api.cpp), GET/HEAD/PUT/DELETE /api/scores/{id}/music:
//  - PUT stores the body as the score's recording (201 the first time, 200 when it replaces
//    one; only after the commit). Its Content-Type must be one of canonical_audio_type()'s
//    (else 415) and agree with the bytes' magic (audio_type.hpp), else 422 kProblemInvalidAudio
//    naming both; at most kMaxMusicBody bytes (413).
//  - GET answers the bytes with a strong ETag (the SHA-256), Cache-Control: no-cache and
//    Accept-Ranges: bytes; If-None-Match with the ETag → 304; one `Range: bytes=` range → 206
//    with Content-Range (several ranges or a malformed one: the whole body; If-Range honoured),
//    past the end → 416 with Content-Range: bytes */SIZE. HEAD reads nothing from the store.
//  - DELETE → 204. Unknown score, or a score without music: 404 saying which.
Response music(Service& s, const Request& req, const Match& m);
// The avatar routes (server/http/avatar_api.cpp), GET /api/avatars, POST /api/avatars,
// GET/HEAD/DELETE /api/avatars/{id}:
//  - POST takes a GLB or VRM (model/gltf-binary, model/vrm, application/octet-stream) or a glTF
//    with embedded buffers (model/gltf+json), at most kMaxAvatarBody bytes (413), else 415.
//    It must load as a humanoid with the project's loader (engine/avatar/rig.hpp): else 422
//    kProblemInvalidAvatar with the loader's message (the missing bones named). Stored as the
//    GLB the loader writes back (what serve --avatar serves); 201 with Location after the
//    commit, the body the avatar's JSON. `?name=` (1-100 bytes) names it (default: its id).
//  - GET /api/avatars: {"avatars": [...]}, oldest first. GET /api/avatars/{id}: the GLB with
//    a strong ETag (its SHA-256) and Cache-Control: no-cache; If-None-Match → 304; HEAD reads
//    only the metadata.
//  - DELETE → 204; 409 kProblemAvatarInUse while a room is solved on it (naming the rooms).
//  - Unknown avatar: 404.
Response avatars(Service& s, const Request& req, const Match& m);

// Lower-case hex of a SHA-256 digest (a stored representation's ETag value).
std::string hex_digest(const std::array<std::uint8_t, 32>& d);
// If-None-Match (RFC 9110 §13.1.2): "*" or a list of entity tags matching `etag` (a quoted
// strong tag), compared weakly.
bool none_match(std::string_view header, const std::string& etag);

// The hello's description of a stored recording.
proto::MusicRef music_ref(const std::string& score_id, const storage::MusicMeta& meta);

// The request head, checked before anything else is done with it; a refusal (to be sent with
// the connection closed) or nullopt:
//  - framing (RFC 9112 §3.2, §6.1, §6.3): an HTTP/1.1 request without a Host, any request with
//    two, Transfer-Encoding on HTTP/1.0 or together with Content-Length: 400; a transfer coding
//    other than exactly `chunked`: 501 (so that no body is ever read as a second request);
//  - without an access token, the Host must name this service (against DNS rebinding):
//    host_allowed(), else 403.
std::optional<Response> check_head(const Service& s, const Request& req);

// A Host header value (name or address, optional :port) that a service without a token answers:
// `localhost` and `*.localhost`, IP address literals (a rebinding attack needs a DNS name), the
// configured --allowed-host names and the hosts of the --origin values. Case-insensitive.
bool host_allowed(const Config& c, std::string_view host);

// "Scheme://host[:port]" lower-cased, without a trailing '/' and without the scheme's default
// port, for comparing Origin values.
std::string normalize_origin(std::string_view origin);

// Headers on every answer: X-Content-Type-Options nosniff, Referrer-Policy no-referrer, and on
// HTML a Content-Security-Policy (own origin only, the page's inline import map by its hash,
// no framing) and X-Frame-Options DENY.
void add_security_headers(Response& res);

// Exports: at most kMaxExportDancerFrames sampled poses (dancers x frames at the export's
// frame rate) per export, past it 422 (kProblemExportTooLong); at most kMaxConcurrentExports
// at once, past it 503 (kProblemExportBusy) with Retry-After. `?fps=` is kMinExportFps to
// kMaxExportFps (default 30).
inline constexpr std::size_t kMaxExportDancerFrames = 54000;  // 30 min of one dancer at 30 fps
inline constexpr int kMaxConcurrentExports = 1;
inline constexpr double kMinExportFps = 1.0;
inline constexpr double kMaxExportFps = 1000.0;

}  // namespace server::http
