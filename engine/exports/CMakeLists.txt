# What the engine writes for other programs: the pose JSON, glTF binary (avatar + animation) and
# BVH (with a reader for round trips and imports).
add_library(engine_exports STATIC pose_json.cpp frame_grid.cpp gltf_export.cpp avatar_export.cpp avatar_dancers.cpp bvh_names.cpp bvh_export.cpp
                                   bvh_import.cpp)
target_include_directories(engine_exports PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(engine_exports PUBLIC engine_rules engine_motion engine_avatar
                                     PRIVATE nlohmann_json::nlohmann_json)
