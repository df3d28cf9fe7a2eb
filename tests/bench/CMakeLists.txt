# Google Benchmark programs; scripts/bench.sh runs them all and prints their figures.
add_executable(bench_score_parser score_parser_bench.cpp)
target_link_libraries(bench_score_parser PRIVATE benchmark::benchmark engine_score)
add_executable(bench_proto proto_bench.cpp)
target_link_libraries(bench_proto PRIVATE benchmark::benchmark proto)
# as proto/quat.cpp: the reference packer without fused multiply-adds
set_source_files_properties(proto_bench.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
add_executable(bench_rules rules_bench.cpp)
target_link_libraries(bench_rules PRIVATE benchmark::benchmark engine_rules)
add_executable(bench_motion motion_bench.cpp)
target_link_libraries(bench_motion PRIVATE benchmark::benchmark engine_motion)
add_executable(bench_stream stream_bench.cpp)
target_link_libraries(bench_stream PRIVATE benchmark::benchmark engine_motion proto)
target_compile_definitions(bench_stream PRIVATE ARABESQUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
