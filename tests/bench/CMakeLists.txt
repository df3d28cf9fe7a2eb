# Google Benchmark programs; scripts/bench.sh runs them all and prints their figures.
