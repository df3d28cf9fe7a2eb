add_library(engine_motion STATIC timing.cpp motion.cpp)
target_include_directories(engine_motion PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(engine_motion PUBLIC engine_rules)
