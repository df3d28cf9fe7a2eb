add_library(engine_exports STATIC pose_json.cpp)
target_include_directories(engine_exports PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(engine_exports PUBLIC engine_rules engine_motion PRIVATE nlohmann_json::nlohmann_json)
