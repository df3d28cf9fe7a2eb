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

// Methods allowed on each path shape.
Match method_match(std::string_view method, std::string_view allow,
                   std::initializer_list<std::pair<std::string_view, Route>> options) {
  Match m;
  for (const auto& [meth, route] : options)
    if (method == meth) {
      m.route = route;
      return m;
    }
  m.route = Route::method_not_allowed;
  m.allow = std::string(allow);
  return m;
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
  auto with_id = [&](Match r, std::string_view id) {
    if (r.route != Route::method_not_allowed) r.id = std::string(id);
    return finish(std::move(r));
  };

  if (seg.size() == 1 && seg[0] == "livez")
    return finish(method_match(method, "GET", {{"GET", Route::livez}}));
  if (seg.size() == 1 && seg[0] == "readyz")
    return finish(method_match(method, "GET", {{"GET", Route::readyz}}));
  if (seg.size() == 1 && seg[0] == "metrics")
    return finish(method_match(method, "GET", {{"GET", Route::metrics}}));

  if (!seg.empty() && seg[0] == "api") {
    if (seg.size() == 2 && seg[1] == "openapi.json")
      return finish(method_match(method, "GET", {{"GET", Route::openapi}}));
    if (seg.size() == 2 && seg[1] == "avatar.glb")
      return finish(method_match(method, "GET", {{"GET", Route::avatar}}));
    if (seg.size() >= 2 && seg[1] == "scores") {
      if (seg.size() == 2)
        return finish(method_match(method, "GET, POST",
                                   {{"GET", Route::scores_list}, {"POST", Route::scores_create}}));
      if (!valid_id(seg[2])) return finish(m);
      if (seg.size() == 3)
        return with_id(method_match(method, "GET, PUT, DELETE",
                                    {{"GET", Route::score_get},
                                     {"PUT", Route::score_put},
                                     {"DELETE", Route::score_delete}}),
                       seg[2]);
      if (seg.size() == 4 && seg[3] == "poses")
        return with_id(method_match(method, "GET", {{"GET", Route::score_poses}}), seg[2]);
      if (seg.size() == 4 && seg[3] == "export.glb")
        return with_id(method_match(method, "GET", {{"GET", Route::score_export_glb}}), seg[2]);
      if (seg.size() == 4 && seg[3] == "export.bvh")
        return with_id(method_match(method, "GET", {{"GET", Route::score_export_bvh}}), seg[2]);
      return finish(m);
    }
    if (seg.size() >= 2 && seg[1] == "rooms") {
      if (seg.size() == 2)
        return finish(method_match(method, "GET, POST",
                                   {{"GET", Route::rooms_list}, {"POST", Route::rooms_create}}));
      if (seg.size() == 3 && valid_id(seg[2]))
        return with_id(method_match(method, "GET, DELETE",
                                    {{"GET", Route::room_get}, {"DELETE", Route::room_delete}}),
                       seg[2]);
    }
    return finish(m);
  }
  if (!seg.empty() && seg[0] == "ws") {
    if (seg.size() == 3 && seg[1] == "rooms" && valid_id(seg[2]))
      return with_id(method_match(method, "GET", {{"GET", Route::room_socket}}), seg[2]);
    return finish(m);
  }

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
  Match r = method_match(method, "GET, HEAD",
                         {{"GET", Route::static_file}, {"HEAD", Route::static_file}});
  if (r.route == Route::static_file) r.file = std::move(file);
  return finish(std::move(r));
}

const std::vector<RouteEntry>& route_table() {
  static const std::vector<RouteEntry> table = {
      {"GET", "/livez"},
      {"GET", "/readyz"},
      {"GET", "/metrics"},
      {"GET", "/api/openapi.json"},
      {"GET", "/api/avatar.glb"},
      {"GET", "/api/scores"},
      {"POST", "/api/scores"},
      {"GET", "/api/scores/{id}"},
      {"PUT", "/api/scores/{id}"},
      {"DELETE", "/api/scores/{id}"},
      {"GET", "/api/scores/{id}/poses"},
      {"GET", "/api/scores/{id}/export.glb"},
      {"GET", "/api/scores/{id}/export.bvh"},
      {"GET", "/api/rooms"},
      {"POST", "/api/rooms"},
      {"GET", "/api/rooms/{id}"},
      {"DELETE", "/api/rooms/{id}"},
      {"GET", "/ws/rooms/{id}"},
  };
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
