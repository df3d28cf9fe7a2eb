# The engine: score -> rules -> key poses -> motion -> exports (engine/pipeline runs the chain).
# No networking.
# Each module is a static library named engine_<folder>; `engine` links them all.
add_subdirectory(score)
add_subdirectory(skeleton)
add_subdirectory(rules)
add_subdirectory(avatar)
add_subdirectory(motion)
add_subdirectory(exports)
add_subdirectory(pipeline)

add_library(engine INTERFACE)
target_link_libraries(engine INTERFACE engine_score engine_skeleton engine_rules engine_motion
                                        engine_exports engine_pipeline)
