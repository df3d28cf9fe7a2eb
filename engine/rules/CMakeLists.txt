add_library(engine_rules STATIC pose_spec.cpp pose_identity.cpp preset.cpp warning.cpp
            solver.cpp stave.cpp geometry.cpp torso.cpp feet.cpp legs.cpp arms.cpp checks.cpp)
target_include_directories(engine_rules PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(engine_rules PUBLIC engine_score engine_skeleton glm::glm)
