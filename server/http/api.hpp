// The REST surface of the service (server/README.md, server/http/openapi.json): one request in,
// one response out. Synchronous and blocking (SQLite, compiling scores): the HTTP session runs
// it on the worker pool, never on an I/O thread.
//
// Contract:
//  - Every 4xx/5xx answer is application/problem+json (RFC 9457): type, title, status, detail,
//    plus `errors` [{line, column, message}] for a rejected score (422).
//  - A 201 for a score is sent only after the SQLite commit returned.
//  - Writes (POST/PUT/DELETE) need the access token when one is configured, and a browser
//    Origin from the allowlist (or the same origin).
#pragma once

#include <boost/beast/http.hpp>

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
inline constexpr std::size_t kMaxOtherBody = 64u * 1024u;         // every other request
inline constexpr std::size_t kMaxHeaderBytes = 16u * 1024u;       // request line + headers

// A problem+json response (RFC 9457). `type` "about:blank" unless given.
Response problem(unsigned status, std::string_view title, std::string_view detail,
                 unsigned version = 11, bool keep_alive = true, std::string_view type = {});

// The answer to everything but a WebSocket upgrade. `m` is match(req.method_string(),
// req.target()), routed once by the caller.
Response handle(Service& s, const Request& req, const Match& m);

// Access rules shared with the WebSocket upgrade: a rejection, or nullopt when allowed.
// `write`: the request changes something (needs the token when one is configured).
std::optional<Response> check_access(const Service& s, const Request& req, bool write,
                                     std::string_view query_token = {});

// The body limit of a routed request: kMaxScoreBody where its table row takes a score, else
// kMaxOtherBody.
std::size_t body_limit(const Match& m);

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
// frame rate) per export, past it 422 (urn:arabesque:problem:export-too-long); at most
// kMaxConcurrentExports at once, past it 503 with Retry-After.
inline constexpr std::size_t kMaxExportDancerFrames = 54000;  // 30 min of one dancer at 30 fps
inline constexpr int kMaxConcurrentExports = 1;

}  // namespace server::http
