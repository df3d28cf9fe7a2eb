# Two commands do everything on a fresh Debian 12 machine:
#   make run    install what is missing, build, start the service with the bundled scores
#   make test   install what is missing, build, run every test (the plain build; AddressSanitizer
#               + UBSan and ThreadSanitizer builds, the service's black-box tests included; a
#               short fuzz run)
# Other targets: build, asan, tsan, fuzz (long libFuzzer run), fuzz-smoke, bench, load (the
# capacity run, ~25 min: tests/load/capacity.mjs, then the floor run, ~9 min: tests/load/floor.mjs,
# alone as load-floor), poses (every key pose of every bundled score and
# of the canonical positions, tests/viewer/canonical/,
# rendered from the front and the side into build/artifacts/poses, ~10 min), rehearsal (the page's
# Chromium checks at all five tablet sizes), test-blender (optional), clean.

JOBS        ?= $(shell nproc)
BUILD       ?= build
ASAN_BUILD  ?= build-asan
FUZZ_BUILD  ?= build-fuzz
TSAN_BUILD  ?= build-tsan
FUZZ_SECONDS ?= 600
CMAKE_GEN   := -G Ninja
# Debug information: line tables only (-g1) keep file:line in the sanitizers' stack traces, in
# perf and in gdb's backtraces, and build about a quarter faster than -g; `make DEBUG_INFO=-g`
# on a fresh build folder keeps variables for a debugger. ARABESQUE_UNITY: CMakeLists.txt.
DEBUG_INFO  ?= -g1
CMAKE_COMMON := $(CMAKE_GEN) -DARABESQUE_UNITY=ON

.PHONY: all setup build asan tsan poses rehearsal music-drift music-bench test test-plain test-asan test-tsan test-blender fuzz fuzz-smoke bench bench-scaleout load load-floor run clean

all: build

setup:
	@scripts/setup.sh

$(BUILD)/build.ninja: CMakeLists.txt
	cmake -S . -B $(BUILD) $(CMAKE_COMMON) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 $(DEBUG_INFO) -DNDEBUG"

build: setup $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

# The AddressSanitizer build uses clang++: at -O0 with the sanitizers it compiles the Beast-heavy
# sources in about 0.6x GCC's CPU time (README, "make test's time"), and the project then builds
# with both compilers' warnings. It leaves out the programs that test nothing (ARABESQUE_TOOLS).
$(ASAN_BUILD)/build.ninja: CMakeLists.txt
	cmake -S . -B $(ASAN_BUILD) $(CMAKE_COMMON) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
	  -DARABESQUE_SANITIZE=ON -DARABESQUE_BENCH=OFF -DARABESQUE_TOOLS=OFF \
	  -DCMAKE_CXX_FLAGS_DEBUG="-O0 $(DEBUG_INFO)"

# Everything under AddressSanitizer and UBSan, the service and its black-box tests included
# (the tests start this build's own `arabesque serve`).
asan: setup $(ASAN_BUILD)/build.ninja
	cmake --build $(ASAN_BUILD) -j $(JOBS)

# The service and its tests under ThreadSanitizer (only the server's targets are built).
$(TSAN_BUILD)/build.ninja: CMakeLists.txt
	cmake -S . -B $(TSAN_BUILD) $(CMAKE_COMMON) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DARABESQUE_TSAN=ON \
	  -DARABESQUE_BENCH=OFF -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 $(DEBUG_INFO) -DNDEBUG"

TSAN_TARGETS := arabesque pg_fixture server_api_test server_tools_api_test server_ws_test server_ws_wire_test server_hardening_test \
  server_store_test server_music_test server_music_store_test server_scaleout_test \
  server_io_pool_test

tsan: setup $(TSAN_BUILD)/build.ninja
	cmake --build $(TSAN_BUILD) -j $(JOBS) --target $(TSAN_TARGETS)

$(FUZZ_BUILD)/build.ninja: CMakeLists.txt
	CXX=clang++ cmake -S . -B $(FUZZ_BUILD) $(CMAKE_COMMON) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DARABESQUE_FUZZ=ON -DARABESQUE_BENCH=OFF -DARABESQUE_SERVER=OFF \
	  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 $(DEBUG_INFO) -DNDEBUG"

fuzz-build: setup $(FUZZ_BUILD)/build.ninja
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzz_targets

# A short bounded run of every fuzz target (part of make test).
fuzz-smoke: fuzz-build
	scripts/fuzz.sh $(FUZZ_BUILD) 12

# The long run: FUZZ_SECONDS per target.
fuzz: fuzz-build
	scripts/fuzz.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

test-plain: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

# A duet's GLB and BVHs imported by Debian's Blender, headless (tests/blender/import_exports.py).
# Optional, not part of `make test`: needs `apt-get install blender python3-numpy`.
BLENDER_WORK = $(BUILD)/artifacts/blender
test-blender: build
	@command -v blender >/dev/null || { echo "test-blender: Blender is not installed (apt-get install blender python3-numpy)"; exit 1; }
	mkdir -p $(BLENDER_WORK)
	$(BUILD)/server/arabesque export tests/engine/exports/data/duet.bmn -o $(BLENDER_WORK)/duet.glb --fps 24
	$(BUILD)/server/arabesque export tests/engine/exports/data/duet.bmn -o $(BLENDER_WORK)/A.bvh --fps 24 --dancer A
	$(BUILD)/server/arabesque export tests/engine/exports/data/duet.bmn -o $(BLENDER_WORK)/D.bvh --fps 24 --dancer D
	blender -b --factory-startup --python-exit-code 1 --python tests/blender/import_exports.py -- \
	  $(BLENDER_WORK)/duet.glb 24 A=$(BLENDER_WORK)/A.bvh D=$(BLENDER_WORK)/D.bvh

# The rehearsal page's Chromium checks at all five tablet sizes and every bundled score's stave
# (ctest runs two sizes and three staves).
rehearsal: build
	ARABESQUE_BIN=$(BUILD)/server/arabesque ARABESQUE_REHEARSAL_ARTIFACTS=$(BUILD)/artifacts/rehearsal \
	  node --test tests/viewer/rehearsal.test.mjs

test-asan: asan
	ARABESQUE_SANITIZED=1 ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
	  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir $(ASAN_BUILD) --output-on-failure -j $(JOBS) -LE 'viewer|load'

# The C++ black-box service tests against the ThreadSanitizer build (halts on the first race).
test-tsan: tsan
	ARABESQUE_SANITIZED=1 TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
	  ctest --test-dir $(TSAN_BUILD) --output-on-failure -j $(JOBS) -L server -LE node

test: test-plain test-asan test-tsan fuzz-smoke

bench: build
	scripts/bench.sh $(BUILD)

# control propagation conductor -> viewer: one SQLite instance, and three on one PostgreSQL
bench-scaleout: build
	$(BUILD)/tests/server/scaleout_propagation 200

# The service's capacity against the Node peer under arabesque-load, then its CPU per frame
# against the machine's floor (tests/load/floor.mjs, ~9 min; alone: make load-floor) (README,
# "Benchmarks").
load: build
	node tests/load/capacity.mjs --build $(BUILD)
	node tests/load/floor.mjs --build $(BUILD)

load-floor: build
	node tests/load/floor.mjs --build $(BUILD)

# Every key pose of every bundled score, from the audience and the side, in Chromium, each
# picture checked (tests/viewer/poses.test.mjs); make test renders one pose per score.
poses: build
	ARABESQUE_POSES=all ARABESQUE_POSE_ARTIFACTS=$(CURDIR)/$(BUILD)/artifacts/poses \
	  ARABESQUE_BIN=$(CURDIR)/$(BUILD)/server/arabesque node --test tests/viewer/poses.test.mjs

# The music test with MUSIC_SECONDS (60) of playback on three tablets and its drift
# (web-viewer/README.md, "Music"); ctest runs the short version. music-bench: the issue's
# 5-minute benchmark (README, "Benchmarks").
MUSIC_SECONDS ?= 60
music-drift: build
	ARABESQUE_MUSIC_DRIFT_SECONDS=$(MUSIC_SECONDS) ARABESQUE_BIN=$(CURDIR)/$(BUILD)/server/arabesque \
	  node --test tests/viewer/music.test.mjs

music-bench:
	$(MAKE) music-drift MUSIC_SECONDS=300

run: build
	$(BUILD)/server/arabesque serve

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(TSAN_BUILD) $(FUZZ_BUILD)
