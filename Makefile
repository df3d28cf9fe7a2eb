# Two commands do everything on a fresh Debian 12 machine:
#   make run    install what is missing, build, start the service with the bundled scores
#   make test   install what is missing, build, run every test (plain build, its service tests
#               again against an epoll build, sanitized build, fuzz smoke)
# Other targets: build, asan, fuzz (long libFuzzer run), fuzz-smoke, bench, load (the capacity
# run, ~25 min: tests/load/capacity.mjs, with an epoll build of the service beside it), clean.

JOBS        ?= $(shell nproc)
BUILD       ?= build
ASAN_BUILD  ?= build-asan
FUZZ_BUILD  ?= build-fuzz
EPOLL_BUILD ?= build-epoll
FUZZ_SECONDS ?= 600
CMAKE_GEN   := -G Ninja

.PHONY: all setup build asan test test-plain test-epoll test-asan fuzz fuzz-smoke bench load run clean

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

# The service's program built on epoll (-DARABESQUE_IO_URING=OFF, as in docker/), beside the
# default build which takes io_uring where the machine allows it: test-epoll and load use it.
$(EPOLL_BUILD)/build.ninja: CMakeLists.txt
	cmake -S . -B $(EPOLL_BUILD) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DARABESQUE_IO_URING=OFF \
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

# The black-box service tests (api, ws, the Node clients) once more against an epoll build of the
# program: the default build takes io_uring where the machine allows it, the Docker image epoll.
test-epoll: build $(EPOLL_BUILD)/build.ninja
	cmake --build $(EPOLL_BUILD) -j $(JOBS) --target arabesque
	ARABESQUE_SERVER_BIN=$(CURDIR)/$(EPOLL_BUILD)/server/arabesque ARABESQUE_EXPECT_LOOP=epoll \
	  ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) -L server

test: test-plain test-epoll test-asan fuzz-smoke

bench: build
	scripts/bench.sh $(BUILD)

# The service's capacity against the Node peer under arabesque-load (README, "Benchmarks").
# The capacity run measures the epoll build side by side with the default build's event loop.
load: build $(EPOLL_BUILD)/build.ninja
	cmake --build $(EPOLL_BUILD) -j $(JOBS) --target arabesque
	node tests/load/capacity.mjs --build $(BUILD) --epoll-build $(EPOLL_BUILD)

run: build
	$(BUILD)/server/arabesque serve

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) $(FUZZ_BUILD) $(EPOLL_BUILD)
