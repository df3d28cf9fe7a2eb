// The REST surface of the service (interfaces.md, server/http/openapi.json): one request in,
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

// The answer to everything but a WebSocket upgrade.
Response handle(Service& s, const Request& req);

// Access rules shared with the WebSocket upgrade: a rejection, or nullopt when allowed.
// `write`: the request changes something (needs the token when one is configured).
std::optional<Response> check_access(const Service& s, const Request& req, bool write,
                                     std::string_view query_token = {});

// The body limit for a request with this method and target (kMaxScoreBody or kMaxOtherBody).
std::size_t body_limit(std::string_view method, std::string_view target);

}  // namespace server::http
