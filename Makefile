# Two commands do everything on a fresh Debian 12 machine:
#   make run    install what is missing, build, start the service with the bundled scores
#   make test   install what is missing, build, run every test (plain and sanitized builds, a
#               short fuzz run)
# Other targets: build, asan, fuzz (long libFuzzer run), fuzz-smoke, bench, load (the capacity
# run, ~30 min: tests/load/capacity.mjs, with the experimental io_uring build beside it), test-uring, clean.

JOBS        ?= $(shell nproc)
BUILD       ?= build
ASAN_BUILD  ?= build-asan
FUZZ_BUILD  ?= build-fuzz
URING_BUILD ?= build-uring
FUZZ_SECONDS ?= 600
CMAKE_GEN   := -G Ninja

.PHONY: all setup build asan test test-plain test-uring test-asan fuzz fuzz-smoke bench load run clean

all: build

setup:
	@scripts/setup.sh

$(BUILD)/build.ninja: CMakeLists.txt
	cmake -S . -B $(BUILD) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=RelWithDebInfo

build: setup $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

$(ASAN_BUILD)/build.ninja: CMakeLists.txt
	cmake -S . -B $(ASAN_BUILD) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=Debug -DARABESQUE_SANITIZE=ON \
	  -DARABESQUE_BENCH=OFF -DARABESQUE_SERVER=OFF

# The engine under AddressSanitizer and UBSan (the server has its own plain-build tests).
asan: setup $(ASAN_BUILD)/build.ninja
	cmake --build $(ASAN_BUILD) -j $(JOBS)

# The service built on asio's io_uring backend (-DARABESQUE_IO_URING=ON, experimental): `make
# load` measures it beside the default epoll build, `make test-uring` runs the black-box service
# tests against it. Neither is part of make test.
$(URING_BUILD)/build.ninja: CMakeLists.txt
	cmake -S . -B $(URING_BUILD) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DARABESQUE_IO_URING=ON \
	  -DARABESQUE_BENCH=OFF

$(FUZZ_BUILD)/build.ninja: CMakeLists.txt
	CXX=clang++ cmake -S . -B $(FUZZ_BUILD) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DARABESQUE_FUZZ=ON -DARABESQUE_BENCH=OFF -DARABESQUE_SERVER=OFF

fuzz-build: setup $(FUZZ_BUILD)/build.ninja
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzz_targets

# A short bounded run of every fuzz target (part of make test).
fuzz-smoke: fuzz-build
	scripts/fuzz.sh $(FUZZ_BUILD) 20

# The long run: FUZZ_SECONDS per target.
fuzz: fuzz-build
	scripts/fuzz.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

test-plain: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

test-asan: asan
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir $(ASAN_BUILD) --output-on-failure -j $(JOBS) -LE nosan

# The black-box service tests (api, ws, the Node clients) against the io_uring build's program.
test-uring: build $(URING_BUILD)/build.ninja
	cmake --build $(URING_BUILD) -j $(JOBS) --target arabesque
	ARABESQUE_SERVER_BIN=$(CURDIR)/$(URING_BUILD)/server/arabesque ARABESQUE_EXPECT_LOOP=io_uring \
	  ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) -L server

test: test-plain test-asan fuzz-smoke

bench: build
	scripts/bench.sh $(BUILD)

# The service's capacity against the Node peer under arabesque-load (README, "Benchmarks").
# The capacity run measures the io_uring build side by side with the default (epoll) build.
load: build $(URING_BUILD)/build.ninja
	cmake --build $(URING_BUILD) -j $(JOBS) --target arabesque
	node tests/load/capacity.mjs --build $(BUILD) --uring-build $(URING_BUILD)

run: build
	$(BUILD)/server/arabesque serve

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD) $(URING_BUILD)
