add_library(engine_skeleton STATIC skeleton.cpp limits.cpp gltf_loader.cpp)
target_include_directories(engine_skeleton PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(engine_skeleton PUBLIC glm::glm PRIVATE TinyGLTF::TinyGLTF)
