#include "server/http/router.hpp"

#include <array>

namespace server::http {

namespace {

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::vector<std::string_view> split_path(std::string_view path) {
  std::vector<std::string_view> out;
  std::size_t i = 1;  // skip the leading '/'
  while (i <= path.size()) {
    const std::size_t j = path.find('/', i);
    const std::size_t end = j == std::string_view::npos ? path.size() : j;
    out.push_back(path.substr(i, end - i));
    if (j == std::string_view::npos) break;
    i = j + 1;
  }
  return out;
}

bool parse_query(std::string_view q, Query& out, std::string& error) {
  if (q.empty()) return true;
  std::size_t i = 0;
  while (i <= q.size()) {
    const std::size_t j = q.find('&', i);
    const std::string_view item = q.substr(i, (j == std::string_view::npos ? q.size() : j) - i);
    if (!item.empty()) {
      const std::size_t eq = item.find('=');
      auto key = percent_decode(item.substr(0, eq), true);
      auto value = percent_decode(eq == std::string_view::npos ? "" : item.substr(eq + 1), true);
      if (!key || !value) {
        error = "bad percent escape in the query";
        return false;
      }
      for (const auto& [k, v] : out.params)
        if (k == *key) {
          error = "query parameter \"" + *key + "\" given twice";
          return false;
        }
      if (out.params.size() == kMaxQueryParams) {
        error = "too many query parameters";
        return false;
      }
      out.params.emplace_back(std::move(*key), std::move(*value));
    }
    if (j == std::string_view::npos) break;
    i = j + 1;
  }
  return true;
}

// `path` is a table template ("/api/scores/{id}"); `seg` the request's decoded segments. The
// {id} segment, when there is one, goes to `id`. bad_id: the path is the template's but its id
// breaks kIdPattern.
enum class PathMatch { no, yes, bad_id };
PathMatch path_matches(std::string_view path, const std::vector<std::string_view>& seg,
                       std::string_view& id) {
  std::size_t i = 0;
  std::size_t at = 1;  // after the leading '/'
  bool id_ok = true;
  while (at <= path.size()) {
    const std::size_t slash = path.find('/', at);
    const std::string_view part =
        path.substr(at, (slash == std::string_view::npos ? path.size() : slash) - at);
    if (i >= seg.size()) return PathMatch::no;
    if (part == "{id}") {
      id_ok = valid_id(seg[i]);
      id = seg[i];
    } else if (part != seg[i]) {
      return PathMatch::no;
    }
    ++i;
    if (slash == std::string_view::npos) break;
    at = slash + 1;
  }
  if (i != seg.size()) return PathMatch::no;
  return id_ok ? PathMatch::yes : PathMatch::bad_id;
}

// Adds `method` to a comma-separated Allow value once (GET brings HEAD along).
void allow_method(std::string& allow, std::string_view method) {
  auto add = [&](std::string_view m) {
    if (allow.find(m) != std::string::npos) return;
    if (!allow.empty()) allow += ", ";
    allow += m;
  };
  add(method);
  if (method == "GET") add("HEAD");
}

// Whether `key` is one of the comma-separated `keys`.
bool key_listed(std::string_view keys, std::string_view key) {
  while (!keys.empty()) {
    const std::size_t comma = keys.find(',');
    if (keys.substr(0, comma) == key) return true;
    if (comma == std::string_view::npos) break;
    keys.remove_prefix(comma + 1);
  }
  return false;
}

Match bad(std::string why) {
  Match m;
  m.route = Route::bad_request;
  m.error = std::move(why);
  return m;
}

}  // namespace

std::optional<std::string> Query::get(std::string_view key) const {
  for (const auto& [k, v] : params)
    if (k == key) return v;
  return std::nullopt;
}

bool valid_id(std::string_view id) noexcept {
  if (id.empty() || id.size() > kMaxIdBytes || id.front() == '.') return false;
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::optional<std::string> percent_decode(std::string_view s, bool plus_is_space) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '%') {
      if (i + 2 >= s.size()) return std::nullopt;
      const int hi = hex_value(s[i + 1]), lo = hex_value(s[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      out.push_back(static_cast<char>(hi * 16 + lo));
      i += 2;
    } else if (c == '+' && plus_is_space) {
      out.push_back(' ');
    } else {
      out.push_back(c);
    }
  }
  return out;
}

Match match(std::string_view method, std::string_view target) {
  if (target.empty() || target.front() != '/') return bad("the target must be a path");
  if (target.size() > kMaxTargetBytes) return bad("the target is too long");
  const std::size_t qpos = target.find('?');
  const std::string_view raw_path = target.substr(0, qpos);
  const std::string_view raw_query =
      qpos == std::string_view::npos ? std::string_view{} : target.substr(qpos + 1);
  if (raw_path.find('#') != std::string_view::npos) return bad("a fragment in the target");
  auto decoded = percent_decode(raw_path, false);
  if (!decoded) return bad("bad percent escape in the path");
  const std::string& path = *decoded;
  for (char c : path)
    if (c == '\0' || c == '\\' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f)
      return bad("a control character or backslash in the path");

  Query query;
  std::string qerror;
  if (!parse_query(raw_query, query, qerror)) return bad(qerror);

  const auto seg = split_path(path);
  Match m;
  auto finish = [&](Match r) {
    r.query = std::move(query);
    return r;
  };

  // the table: every row whose path matches, then the one with this method (HEAD: GET's)
  std::string allow;
  std::string_view id;
  bool bad_id = false;
  const RouteSpec* found = nullptr;
  std::string_view found_id;
  for (const auto& spec : routes()) {
    id = {};
    const PathMatch pm = path_matches(spec.path, seg, id);
    if (pm == PathMatch::no) continue;
    if (pm == PathMatch::bad_id) {
      bad_id = true;
      continue;
    }
    allow_method(allow, spec.method);
    const bool same = spec.method == method || (method == "HEAD" && spec.method == "GET");
    if (same && !found) {
      found = &spec;
      found_id = id;
    }
  }
  if (found) {
    Match r;
    r.route = found->route;
    r.spec = found;
    r.id = std::string(found_id);
    for (const auto& [k, v] : query.params)
      if (!key_listed(found->query, k))
        return bad("unknown query parameter \"" + k.substr(0, 64) + "\"" +
                   (found->query.empty() ? std::string(" (this route takes none)")
                                         : " (this route takes " + std::string(found->query) + ")"));
    return finish(std::move(r));
  }
  if (!allow.empty()) {
    allow_method(allow, "OPTIONS");
    m.route = method == "OPTIONS" ? Route::options : Route::method_not_allowed;
    m.allow = std::move(allow);
    return finish(std::move(m));
  }
  if (bad_id)
    return bad("an id is 1 to 64 of A-Z a-z 0-9 . _ - and does not start with '.'");
  if (!seg.empty() && (seg[0] == "api" || seg[0] == "ws")) return finish(m);

  // the viewer's static files
  std::string file;
  for (std::size_t i = 0; i < seg.size(); ++i) {
    const std::string_view s = seg[i];
    if (s.empty()) {
      if (i + 1 == seg.size()) break;  // a trailing '/': the folder's index.html
      return finish(m);                // "//": not a file we serve
    }
    if (s.front() == '.') return finish(m);  // ".", "..", hidden files
    if (!file.empty()) file.push_back('/');
    file.append(s);
  }
  if (file.empty() || path.back() == '/') file += file.empty() ? "index.html" : "/index.html";
  Match r;
  if (method == "GET" || method == "HEAD") {
    r.route = Route::static_file;
    r.file = std::move(file);
  } else {
    r.route = method == "OPTIONS" ? Route::options : Route::method_not_allowed;
    r.allow = "GET, HEAD, OPTIONS";
  }
  return finish(std::move(r));
}

const std::vector<RouteSpec>& routes() {
  static const std::vector<RouteSpec> table = {
      {"GET", "/livez", Route::livez, false, "", true},
      {"GET", "/readyz", Route::readyz, false, "", true},
      {"GET", "/metrics", Route::metrics, false, "", true},
      {"GET", "/api/openapi.json", Route::openapi},
      {"GET", "/api/avatar.glb", Route::avatar},
      {"GET", "/api/scores", Route::scores_list},
      {"POST", "/api/scores", Route::scores_create, true},
      {"GET", "/api/scores/{id}", Route::score_get, false, "revision"},
      {"PUT", "/api/scores/{id}", Route::score_put, true},
      {"DELETE", "/api/scores/{id}", Route::score_delete},
      {"GET", "/api/scores/{id}/poses", Route::score_poses, false, "revision"},
      {"GET", "/api/scores/{id}/notation", Route::score_notation, false, "revision"},
      {"GET", "/api/scores/{id}/export.glb", Route::score_export_glb, false, "revision,dancer,fps"},
      {"GET", "/api/scores/{id}/export.bvh", Route::score_export_bvh, false,
       "revision,dancer,fps,units"},
      {"GET", "/api/scores/{id}/music", Route::score_music_get},
      {"PUT", "/api/scores/{id}/music", Route::score_music_put, false, "", false, true},
      {"DELETE", "/api/scores/{id}/music", Route::score_music_delete},
      {"GET", "/api/scores/{id}/music/alignment", Route::score_alignment_get, false, "revision"},
      {"PUT", "/api/scores/{id}/music/alignment", Route::score_alignment_put, true},
      {"GET", "/api/avatars", Route::avatars_list},
      {"POST", "/api/avatars", Route::avatars_create, false, "name", false, false, true},
      {"GET", "/api/avatars/{id}", Route::avatar_get},
      {"DELETE", "/api/avatars/{id}", Route::avatar_delete},
      {"GET", "/api/rooms", Route::rooms_list},
      {"POST", "/api/rooms", Route::rooms_create},
      {"GET", "/api/rooms/{id}", Route::room_get},
      {"DELETE", "/api/rooms/{id}", Route::room_delete},
      {"GET", "/ws/rooms/{id}", Route::room_socket, false, "role,token"},
  };
  return table;
}

const std::vector<RouteEntry>& route_table() {
  static const std::vector<RouteEntry> table = [] {
    std::vector<RouteEntry> out;
    for (const auto& r : routes()) out.push_back({r.method, r.path});
    return out;
  }();
  return table;
}

std::string_view mime_type(std::string_view name) noexcept {
  const std::size_t dot = name.rfind('.');
  if (dot == std::string_view::npos) return "application/octet-stream";
  std::string ext;
  for (char c : name.substr(dot + 1)) ext.push_back(c >= 'A' && c <= 'Z' ? char(c + 32) : c);
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 22> kTypes = {{
      {"html", "text/html; charset=utf-8"},
      {"htm", "text/html; charset=utf-8"},
      {"css", "text/css; charset=utf-8"},
      {"js", "text/javascript; charset=utf-8"},
      {"mjs", "text/javascript; charset=utf-8"},
      {"json", "application/json"},
      {"map", "application/json"},
      {"txt", "text/plain; charset=utf-8"},
      {"bmn", "text/plain; charset=utf-8"},
      {"svg", "image/svg+xml"},
      {"png", "image/png"},
      {"jpg", "image/jpeg"},
      {"jpeg", "image/jpeg"},
      {"gif", "image/gif"},
      {"webp", "image/webp"},
      {"ico", "image/x-icon"},
      {"wasm", "application/wasm"},
      {"glb", "model/gltf-binary"},
      {"gltf", "model/gltf+json"},
      {"vrm", "model/gltf-binary"},
      {"woff2", "font/woff2"},
      {"webmanifest", "application/manifest+json"},
  }};
  for (const auto& [e, t] : kTypes)
    if (e == ext) return t;
  return "application/octet-stream";
}

}  // namespace server::http
