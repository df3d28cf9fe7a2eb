// The music routes of the REST surface: GET/HEAD/PUT/DELETE /api/scores/{id}/music (one
// recording per score; contract in api.hpp, server/README.md and openapi.json), and the stored
// representations' validators (hex_digest, none_match) the avatar routes share.
#include <boost/beast/http.hpp>

#include <charconv>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "server/http/api.hpp"
#include "server/http/audio_type.hpp"
#include "server/http/sha256.hpp"

namespace server::http {

std::string hex_digest(const std::array<std::uint8_t, 32>& d) {
  std::string out;
  char b[3];
  for (auto v : d) {
    std::snprintf(b, sizeof b, "%02x", v);
    out += b;
  }
  return out;
}

bool none_match(std::string_view header, const std::string& etag) {
  while (!header.empty()) {
    const std::size_t comma = header.find(',');
    std::string_view tag = trim(header.substr(0, comma));
    if (tag == "*") return true;
    if (tag.substr(0, 2) == "W/") tag.remove_prefix(2);
    if (tag == etag) return true;
    if (comma == std::string_view::npos) break;
    header.remove_prefix(comma + 1);
  }
  return false;
}

namespace {

using json = nlohmann::json;

std::string etag_of(const storage::MusicMeta& m) { return "\"" + m.sha256 + "\""; }

bool parse_u64(std::string_view s, std::uint64_t& v) {
  if (s.empty() || s.size() > 19) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size();
}

// One `bytes=` range (RFC 9110 §14.1.2) of a representation of `size` bytes.
struct Range {
  enum class Kind { ignore, satisfiable, unsatisfiable } kind = Kind::ignore;
  std::uint64_t first = 0, last = 0;  // inclusive
};
Range parse_range(std::string_view header, std::uint64_t size) {
  Range r;
  header = trim(header);
  if (header.substr(0, 6) != "bytes=") return r;  // another unit: ignored
  const std::string_view spec = trim(header.substr(6));
  if (spec.find(',') != std::string_view::npos) return r;  // several ranges: the whole body
  const std::size_t dash = spec.find('-');
  if (dash == std::string_view::npos) return r;
  const std::string_view a = trim(spec.substr(0, dash)), b = trim(spec.substr(dash + 1));
  std::uint64_t x = 0, y = 0;
  if (a.empty()) {  // suffix: the last y bytes
    if (!parse_u64(b, y)) return r;
    if (y == 0 || size == 0) return {Range::Kind::unsatisfiable};
    return {Range::Kind::satisfiable, size - std::min(y, size), size - 1};
  }
  if (!parse_u64(a, x)) return r;
  if (b.empty()) y = size ? size - 1 : 0;
  else if (!parse_u64(b, y) || y < x) return r;  // an invalid range: ignored
  if (x >= size) return {Range::Kind::unsatisfiable};
  return {Range::Kind::satisfiable, x, std::min(y, size - 1)};
}

void representation_headers(Response& res, const storage::MusicMeta& m) {
  res.set(bhttp::field::etag, etag_of(m));
  // a tablet keeps its copy and revalidates it (304) before each use
  res.set(bhttp::field::cache_control, "no-cache");
  res.set(bhttp::field::accept_ranges, "bytes");
}

Response get_music(Service& s, const Request& req, const Match& m) {
  const auto meta = s.store->music_meta(m.id);
  if (!meta) {
    if (!s.store->get(m.id)) return problem_for(req, 404, "Not Found", "no score " + m.id);
    return problem_for(req, 404, "Not Found",
                       "score " + m.id + " has no music; upload it with PUT " +
                           "/api/scores/" + m.id + "/music");
  }
  const std::string etag = etag_of(*meta);
  const std::string_view inm = req[bhttp::field::if_none_match];
  if (!inm.empty() && none_match(inm, etag)) {
    Response res = bare_response(304, req);
    representation_headers(res, *meta);
    return res;
  }
  Range range = parse_range(req[bhttp::field::range], meta->size);
  // If-Range (§13.1.5): the range only if the client's copy is this one (strong comparison)
  const std::string_view if_range = trim(req[bhttp::field::if_range]);
  if (range.kind != Range::Kind::ignore && !if_range.empty() && if_range != etag)
    range.kind = Range::Kind::ignore;
  if (range.kind == Range::Kind::unsatisfiable) {
    Response res = problem_for(req, 416, "Range Not Satisfiable",
                               "the music is " + std::to_string(meta->size) +
                                   " bytes; the range asked for is outside it");
    res.set(bhttp::field::content_range, "bytes */" + std::to_string(meta->size));
    representation_headers(res, *meta);
    return res;
  }
  const bool partial = range.kind == Range::Kind::satisfiable;
  const std::uint64_t first = partial ? range.first : 0;
  const std::uint64_t length = partial ? range.last - range.first + 1 : meta->size;
  Response res = bare_response(partial ? 206 : 200, req);
  res.set(bhttp::field::content_type, meta->content_type);
  representation_headers(res, *meta);
  if (partial)
    res.set(bhttp::field::content_range, "bytes " + std::to_string(range.first) + "-" +
                                             std::to_string(range.last) + "/" +
                                             std::to_string(meta->size));
  if (req.method() == bhttp::verb::head) {  // the headers only: nothing is read
    res.content_length(length);
    return res;
  }
  auto bytes = s.store->read_music(m.id, first, length);
  if (!bytes) return problem_for(req, 404, "Not Found", "score " + m.id + " has no music");
  res.body() = std::move(*bytes);
  res.prepare_payload();
  return res;
}

Response put_music(Service& s, const Request& req, const Match& m) {
  const auto declared = canonical_audio_type(req[bhttp::field::content_type]);
  if (!declared)
    return problem_for(req, 415, "Unsupported Media Type",
                       "send the recording as audio/mpeg, audio/aac, audio/mp4, audio/ogg, "
                       "audio/wav, audio/flac or audio/webm (Content-Type was \"" +
                           std::string(req[bhttp::field::content_type]).substr(0, 100) + "\")");
  const std::string& body = req.body();
  const auto sniffed = sniff_audio(body);
  if (!sniffed)
    return problem_for(req, 422, "Not a recording this service knows",
                       "the body (" + std::to_string(body.size()) + " bytes, beginning " +
                           describe_bytes(body) + ") is not MP3, AAC (ADTS), MP4, Ogg, WAV, "
                           "FLAC or WebM audio; nothing was stored",
                       kProblemInvalidAudio);
  if (!audio_type_matches(*declared, body))
    return problem_for(req, 422, "The recording is not of its declared type",
                       "Content-Type says " + *declared + " but the bytes are " + *sniffed +
                           " (beginning " + describe_bytes(body) +
                           "); send it with Content-Type: " + *sniffed + ". Nothing was stored",
                       kProblemInvalidAudio);
  const bool existed = s.store->music_meta(m.id).has_value();
  const std::string digest = hex_digest(sha256(body));
  if (!s.store->put_music(m.id, *declared, body, digest))
    return problem_for(req, 404, "Not Found", "no score " + m.id);
  const auto meta = s.store->music_meta(m.id);
  if (!meta) return problem_for(req, 500, "Internal Server Error", "the music was not stored");
  s.rooms.set_music(m.id, music_ref(m.id, *meta));
  const std::string url = "/api/scores/" + m.id + "/music";
  Response res = bare_response(existed ? 200 : 201, req);
  res.set(bhttp::field::content_type, "application/json");
  res.set(bhttp::field::etag, etag_of(*meta));
  if (!existed) res.set(bhttp::field::location, url);
  res.body() = json{{"score_id", m.id},
                    {"url", url},
                    {"content_type", meta->content_type},
                    {"bytes", meta->size},
                    {"etag", etag_of(*meta)},
                    {"created_us", meta->created_us}}
                   .dump();
  res.prepare_payload();
  return res;
}

Response delete_music(Service& s, const Request& req, const Match& m) {
  if (!s.store->remove_music(m.id)) {
    if (!s.store->get(m.id)) return problem_for(req, 404, "Not Found", "no score " + m.id);
    return problem_for(req, 404, "Not Found", "score " + m.id + " has no music");
  }
  s.rooms.set_music(m.id, std::nullopt);
  Response res = bare_response(204, req);
  res.prepare_payload();
  return res;
}

}  // namespace

proto::MusicRef music_ref(const std::string& score_id, const storage::MusicMeta& meta) {
  proto::MusicRef r;
  r.url = "/api/scores/" + score_id + "/music";
  r.etag = etag_of(meta);
  r.content_type = meta.content_type;
  r.bytes = meta.size;
  return r;
}

Response music(Service& s, const Request& req, const Match& m) {
  switch (m.route) {
    case Route::score_music_put: return put_music(s, req, m);
    case Route::score_music_delete: return delete_music(s, req, m);
    default: return get_music(s, req, m);
  }
}

}  // namespace server::http
