#include "server/service.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>

#include "engine/score/parser.hpp"
#include "server/http/router.hpp"
#include "server/scale_out.hpp"

namespace server {

std::shared_ptr<const scores::Compiled> CompiledCache::find(const std::string& id, int revision,
                                                            const std::string& avatar) {
  std::lock_guard lock(mu_);
  for (auto it = entries_.begin(); it != entries_.end(); ++it)
    if (it->id == id && it->revision == revision && it->avatar == avatar) {
      entries_.splice(entries_.begin(), entries_, it);
      return entries_.front().compiled;
    }
  return nullptr;
}

void CompiledCache::put(const std::string& id, int revision,
                        std::shared_ptr<const scores::Compiled> c, const std::string& avatar) {
  std::lock_guard lock(mu_);
  entries_.remove_if([&](const Entry& e) {
    const bool same = e.id == id && e.revision == revision && e.avatar == avatar;
    if (same) bytes_ -= e.compiled->bytes;
    return same;
  });
  bytes_ += c->bytes;
  entries_.push_front({id, revision, avatar, std::move(c)});
  while (entries_.size() > kCapacity || (entries_.size() > 1 && bytes_ > kCapacityBytes)) {
    bytes_ -= entries_.back().compiled->bytes;
    entries_.pop_back();
  }
}

void CompiledCache::forget(const std::string& id) {
  std::lock_guard lock(mu_);
  entries_.remove_if([&](const Entry& e) {
    if (e.id == id) bytes_ -= e.compiled->bytes;
    return e.id == id;
  });
}

void CompiledCache::forget_avatar(const std::string& avatar) {
  std::lock_guard lock(mu_);
  entries_.remove_if([&](const Entry& e) {
    if (e.avatar == avatar) bytes_ -= e.compiled->bytes;
    return e.avatar == avatar;
  });
}

std::size_t CompiledCache::bytes() {
  std::lock_guard lock(mu_);
  return bytes_;
}

Service::Service(Config c, std::unique_ptr<storage::Store> s, IoPool& pool)
    : config(std::move(c)), store(std::move(s)), io(pool), rooms(metrics) {}
Service::~Service() = default;

std::shared_ptr<const scores::Compiled> Service::compiled(const storage::Revision& r) {
  if (auto c = cache.find(r.id, r.revision)) return c;
  auto result = scores::compile(r.text, r.id + ".bmn", body());
  if (!result.compiled) return nullptr;
  cache.put(r.id, r.revision, result.compiled);
  return result.compiled;
}

std::shared_ptr<const engine::avatar::Rig> Service::stored_avatar(const std::string& id) {
  const auto glb = store->read_avatar(id);
  if (!glb) return nullptr;
  auto r = engine::avatar::load_rig_memory(
      std::span(reinterpret_cast<const std::uint8_t*>(glb->data()), glb->size()), id + ".glb");
  if (!r.rig) return nullptr;
  return std::make_shared<const engine::avatar::Rig>(std::move(*r.rig));
}

scores::CompileResult Service::compiled_on(const storage::Revision& r, const std::string& avatar_id) {
  scores::CompileResult out;
  if (avatar_id.empty()) {
    out.compiled = compiled(r);
    if (!out.compiled) {
      out.errors.emplace_back();
      out.errors.back().message = "the stored score no longer compiles";
    }
    return out;
  }
  if ((out.compiled = cache.find(r.id, r.revision, avatar_id))) return out;
  const auto rig = stored_avatar(avatar_id);
  if (!rig) {
    out.errors.emplace_back();
    out.errors.back().message = "no avatar " + avatar_id;
    return out;
  }
  out = scores::compile(r.text, r.id + ".bmn", &rig->skeleton);
  if (out.compiled) cache.put(r.id, r.revision, out.compiled, avatar_id);
  return out;
}

std::string new_id(const char* prefix) {
  static std::mutex mu;
  static std::mt19937_64 rng{std::random_device{}()};
  std::uint64_t v;
  {
    std::lock_guard lock(mu);
    v = rng();
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out = prefix;
  for (int i = 0; i < 12; ++i) out.push_back(kHex[(v >> (4 * i)) & 0xf]);
  return out;
}

void load_bundled(Service& s) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(s.config.bundled_dir, ec)) {
    std::cerr << "arabesque serve: no bundled scores folder " << s.config.bundled_dir << "\n";
    return;
  }
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(s.config.bundled_dir, ec))
    if (e.is_regular_file(ec) && e.path().extension() == ".bmn") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  int loaded = 0;
  for (const auto& path : files) {
    std::ifstream in(path, std::ios::binary);
    std::string text(engine::score::kMaxBytes + 1, '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    text.resize(static_cast<std::size_t>(in.gcount()));
    std::string id = "ex-";
    for (char c : path.stem().string()) {
      const bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
      const char lc = (c >= 'A' && c <= 'Z') ? static_cast<char>(c + 32) : c;
      id.push_back(ok || (c >= 'A' && c <= 'Z') ? lc : '-');
    }
    id.resize(std::min<std::size_t>(id.size(), http::kMaxIdBytes));
    auto r = scores::compile(text, path.filename().string(), s.body());
    if (!r.compiled) {
      std::cerr << "arabesque serve: skipping bundled score " << path.string() << ": "
                << (r.errors.empty() ? "invalid" : r.errors.front().format())
                << (r.errors.size() > 1
                        ? " (and " + std::to_string(r.errors.size() - 1) + " more errors)"
                        : "")
                << "\n";
      continue;
    }
    try {
      auto existing = s.store->get(id);
      if (existing && existing->text == text) {
        ++loaded;
        continue;
      }
      if (existing)
        s.store->add_revision(id, r.compiled->title, r.compiled->summary_json(), text);
      else
        s.store->create(id, r.compiled->title, r.compiled->summary_json(), text);
      ++loaded;
    } catch (const storage::StoreError& e) {
      std::cerr << "arabesque serve: cannot store bundled score " << path.string() << ": "
                << e.what() << "\n";
    }
  }
  std::cerr << "arabesque serve: " << loaded << " bundled score(s) from " << s.config.bundled_dir
            << "\n";
}

}  // namespace server
