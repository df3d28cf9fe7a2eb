# The generated default avatar (skinned glTF dancer) and a user's own avatar (rig.hpp: loaded
# with the skeleton's loader and driven by retargeting). Their headers expose tinygltf::Model so
# that exporters can add animations, hence TinyGLTF is a public dependency.
add_library(engine_avatar STATIC avatar.cpp rig.cpp)
target_include_directories(engine_avatar PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(engine_avatar PUBLIC engine_skeleton glm::glm TinyGLTF::TinyGLTF)
