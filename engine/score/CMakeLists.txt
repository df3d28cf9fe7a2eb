add_library(engine_score STATIC diagnostics.cpp lexer.cpp parser.cpp vocabulary.cpp)
target_include_directories(engine_score PUBLIC ${PROJECT_SOURCE_DIR})
