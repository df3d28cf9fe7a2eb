# libFuzzer targets. Built by `make fuzz-build` (clang, -DARABESQUE_FUZZ=ON); run by scripts/fuzz.sh.
# Each target's seed corpus is tests/fuzz/corpus/<target>/ (plus what the script adds).
arabesque_fuzzer(fuzz_score_parser score_parser_fuzz.cpp LIBS engine_score)
# The server's routing and control-message parsing, without Beast: built from their sources
# (the fuzz build has ARABESQUE_SERVER=OFF, so server/ is not added).
arabesque_fuzzer(fuzz_http_routes http_routes_fuzz.cpp ${PROJECT_SOURCE_DIR}/server/http/router.cpp LIBS proto)
arabesque_fuzzer(fuzz_control_message control_message_fuzz.cpp ${PROJECT_SOURCE_DIR}/server/rooms/clock.cpp LIBS proto)
