add_library(engine_rules STATIC pose_spec.cpp preset.cpp solver.cpp warning.cpp)
target_include_directories(engine_rules PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(engine_rules PUBLIC engine_score engine_skeleton glm::glm)
