# The generated default avatar (skinned glTF dancer). Its header exposes tinygltf::Model so that
# exporters can add animations, hence TinyGLTF is a public dependency.
add_library(engine_avatar STATIC avatar.cpp)
target_include_directories(engine_avatar PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(engine_avatar PUBLIC engine_skeleton glm::glm TinyGLTF::TinyGLTF)
