// Writes a test rig (odd_rig.hpp) as .gltf + .bin for the tests outside C++ (the command line,
// three.js in Node, the viewer in Chromium): write_odd_rig mixamo|unreal|unity|vrm0 OUT.gltf
// [SCALE], or write_odd_rig octopus OUT.gltf for a rig that is not a humanoid.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tests/engine/avatar/odd_rig.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: write_odd_rig mixamo|unreal|unity|vrm0|octopus OUT.gltf [SCALE]\n");
    return 2;
  }
  const std::string kind = argv[1];
  const float scale = argc > 3 ? std::strtof(argv[3], nullptr) : 1.0f;
  tinygltf::Model m;
  if (kind == "octopus") {
    m = test_support::make_octopus_rig();
  } else {
    using test_support::Naming;
    const Naming n = kind == "mixamo"   ? Naming::mixamo
                     : kind == "unreal" ? Naming::unreal
                     : kind == "unity"  ? Naming::unity
                     : kind == "vrm0"   ? Naming::vrm0
                                        : static_cast<Naming>(-1);
    if (static_cast<int>(n) < 0) {
      std::fprintf(stderr, "write_odd_rig: unknown rig %s\n", argv[1]);
      return 2;
    }
    m = test_support::make_odd_rig(n, scale);
  }
  if (!test_support::write_gltf(m, argv[2])) {
    std::fprintf(stderr, "write_odd_rig: cannot write %s\n", argv[2]);
    return 1;
  }
  return 0;
}
