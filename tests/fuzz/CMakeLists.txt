# libFuzzer targets. Built by `make fuzz-build` (clang, -DARABESQUE_FUZZ=ON); run by scripts/fuzz.sh.
# Each target's seed corpus is tests/fuzz/corpus/<target>/ (plus what the script adds).
arabesque_fuzzer(fuzz_score_parser score_parser_fuzz.cpp LIBS engine_score)
