// The avatar routes of the REST surface: GET/POST /api/avatars, GET/HEAD/DELETE
// /api/avatars/{id} (humanoid rigs stored like scores; contract in api.hpp, server/README.md
// and openapi.json). An upload is accepted only when the project's loader takes it as a
// humanoid (engine/avatar/rig.hpp), and is stored as the GLB the loader writes back, so that
// every later use (a room solved on it, the viewer drawing it) reads what was checked.
#include <boost/beast/http.hpp>

#include <algorithm>
#include <span>

#include <nlohmann/json.hpp>

#include "engine/avatar/rig.hpp"
#include "server/http/api.hpp"
#include "server/http/sha256.hpp"
#include "server/scale_out.hpp"

namespace server::http {

namespace {

using json = nlohmann::json;

constexpr std::size_t kMaxAvatarName = 100;

std::string etag_of(const storage::AvatarMeta& a) { return "\"" + a.sha256 + "\""; }

// The stored summary with the avatar's identity added.
json avatar_json(const storage::AvatarMeta& a) {
  json j = json::parse(a.summary, nullptr, false);
  if (!j.is_object()) j = json::object();
  j["id"] = a.id;
  j["name"] = a.name;
  j["url"] = rooms::stored_avatar_url(a.id);
  j["bytes"] = a.size;
  j["etag"] = etag_of(a);
  j["created_us"] = a.created_us;
  return j;
}

// The token of the bone naming the loader matched (openapi.json, Avatar.bones).
std::string_view bones_token(engine::skeleton::BoneMapping m) {
  using B = engine::skeleton::BoneMapping;
  switch (m) {
    case B::vrm1: return "vrm1";
    case B::vrm0: return "vrm0";
    case B::extras: return "extras";
    case B::vrm_names: return "vrm_names";
    case B::mixamo: return "mixamo";
    case B::humanoid_names: return "unity";
    case B::unreal: return "unreal";
    case B::none: break;
  }
  return "none";
}

// What the loader measured: {"bones": the naming it matched (bones_token), "height": metres from the floor
// to the top of the head, "warnings": [...]}.
std::string summary_of(const engine::avatar::Rig& rig) {
  namespace sk = engine::skeleton;
  const auto rest = sk::rest_positions(rig.skeleton);
  float top = 0.0f;
  for (std::size_t j = 0; j < sk::kJointCount; ++j)
    if (rig.skeleton.present[j]) top = std::max(top, rest[j].y + rig.skeleton.tip[j].y);
  return json{{"bones", std::string(bones_token(rig.mapping))},
              {"height", top},
              {"warnings", rig.warnings}}
      .dump();
}

Response create(Service& s, const Request& req, const Match& m) {
  const std::string type = media_type(req[bhttp::field::content_type]);
  if (type != "model/gltf-binary" && type != "model/vrm" && type != "application/octet-stream" &&
      type != "model/gltf+json")
    return problem_for(req, 415, "Unsupported Media Type",
                       "send the avatar as model/gltf-binary (a GLB or VRM file), model/vrm, "
                       "application/octet-stream or model/gltf+json (a glTF with embedded "
                       "buffers); Content-Type was \"" +
                           std::string(req[bhttp::field::content_type]).substr(0, 100) + "\"");
  const auto name = m.query.get("name");
  if (name && (name->empty() || name->size() > kMaxAvatarName ||
               std::any_of(name->begin(), name->end(),
                           [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; })))
    return problem_for(req, 400, "Bad Request",
                       "name must be 1 to " + std::to_string(kMaxAvatarName) +
                           " bytes without control characters");
  const std::string& body = req.body();
  const auto loaded = engine::avatar::load_rig_memory(
      std::span(reinterpret_cast<const std::uint8_t*>(body.data()), body.size()), "the avatar");
  if (!loaded.rig)
    return problem_for(req, 422, "Not a humanoid avatar this service can use",
                       loaded.error + "; nothing was stored", kProblemInvalidAvatar);
  const auto glb = engine::avatar::write_rig_glb(loaded.rig->model);
  if (glb.empty())
    return problem_for(req, 500, "Internal Server Error", "the avatar could not be written as GLB");
  const std::string_view bytes(reinterpret_cast<const char*>(glb.data()), glb.size());
  storage::AvatarMeta meta;
  meta.id = new_id("a-");
  meta.name = name ? *name : meta.id;
  meta.summary = summary_of(*loaded.rig);
  meta.sha256 = hex_digest(sha256(bytes));
  const auto stored = s.store->create_avatar(meta, bytes);
  Response res = json_response(201, req, avatar_json(stored));
  res.set(bhttp::field::location, rooms::stored_avatar_url(stored.id));
  res.set(bhttp::field::etag, etag_of(stored));
  return res;
}

Response get(Service& s, const Request& req, const Match& m) {
  const auto meta = s.store->avatar_meta(m.id);
  if (!meta) return problem_for(req, 404, "Not Found", "no avatar " + m.id);
  const std::string etag = etag_of(*meta);
  const auto headers = [&](Response& res) {
    res.set(bhttp::field::etag, etag);
    res.set(bhttp::field::cache_control, "no-cache");  // revalidated (304) before each use
  };
  const std::string_view inm = req[bhttp::field::if_none_match];
  if (!inm.empty() && none_match(inm, etag)) {
    Response res = bare_response(304, req);
    headers(res);
    return res;
  }
  Response res = bare_response(200, req);
  res.set(bhttp::field::content_type, "model/gltf-binary");
  headers(res);
  if (req.method() == bhttp::verb::head) {  // the headers only: the GLB is not read
    res.content_length(meta->size);
    return res;
  }
  auto glb = s.store->read_avatar(m.id);
  if (!glb) return problem_for(req, 404, "Not Found", "no avatar " + m.id);
  res.body() = std::move(*glb);
  res.prepare_payload();
  return res;
}

Response remove(Service& s, const Request& req, const Match& m) {
  if (!s.store->avatar_meta(m.id)) return problem_for(req, 404, "Not Found", "no avatar " + m.id);
  // a room solved on it keeps its poses but would lose the model its tablets draw
  std::vector<std::string> users;
  if (s.scale_out) {
    for (const auto& row : s.scale_out->rows().list())
      if (row.avatar == m.id) users.push_back(row.id);
  } else {
    for (const auto& r : s.rooms.list())
      if (r->info().avatar == m.id) users.push_back(r->id());
  }
  if (!users.empty()) {
    std::string named;
    for (std::size_t i = 0; i < users.size() && i < 10; ++i) named += (i ? ", " : "") + users[i];
    if (users.size() > 10) named += ", ...";
    return problem_for(req, 409, "Conflict",
                       "avatar " + m.id + " is the avatar of " + std::to_string(users.size()) +
                           " room(s) (" + named + "); delete them first. Nothing was deleted",
                       kProblemAvatarInUse);
  }
  if (!s.store->remove_avatar(m.id)) return problem_for(req, 404, "Not Found", "no avatar " + m.id);
  s.cache.forget_avatar(m.id);
  Response res = bare_response(204, req);
  res.prepare_payload();
  return res;
}

}  // namespace

Response avatars(Service& s, const Request& req, const Match& m) {
  switch (m.route) {
    case Route::avatars_list: {
      json list = json::array();
      for (const auto& a : s.store->list_avatars()) list.push_back(avatar_json(a));
      return json_response(200, req, {{"avatars", list}});
    }
    case Route::avatars_create: return create(s, req, m);
    case Route::avatar_delete: return remove(s, req, m);
    default: return get(s, req, m);
  }
}

}  // namespace server::http
