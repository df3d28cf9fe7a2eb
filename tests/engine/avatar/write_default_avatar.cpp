// Writes the default dancer as GLB: write_default_avatar OUT.glb. Exit 0 on success, 1 on a
// write failure, 2 on usage.
#include <cstdio>
#include <fstream>

#include "engine/avatar/avatar.hpp"
#include "engine/skeleton/skeleton.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_default_avatar OUT.glb\n");
    return 2;
  }
  const auto glb = engine::avatar::build_glb(engine::skeleton::default_dancer());
  std::ofstream out(argv[1], std::ios::binary);
  out.write(reinterpret_cast<const char*>(glb.data()), static_cast<std::streamsize>(glb.size()));
  if (glb.empty() || !out) {
    std::fprintf(stderr, "write_default_avatar: cannot write %s\n", argv[1]);
    return 1;
  }
  return 0;
}
