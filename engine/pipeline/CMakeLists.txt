# The score pipeline every caller uses: parse -> solve -> diagnostics -> motion.
add_library(engine_pipeline STATIC pipeline.cpp)
target_include_directories(engine_pipeline PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(engine_pipeline PUBLIC engine_score engine_rules engine_motion)
