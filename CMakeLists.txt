cmake_minimum_required(VERSION 3.25)
project(arabesque VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(ARABESQUE_SANITIZE "Build everything with AddressSanitizer and UBSan" OFF)
option(ARABESQUE_TSAN "Build everything with ThreadSanitizer" OFF)
option(ARABESQUE_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(ARABESQUE_BENCH "Build the Google Benchmark programs" ON)
option(ARABESQUE_SERVER "Build the server and the arabesque program" ON)
# The programs that measure or generate rather than test: proto_make_vectors, the load generator
# and the fan-out floor with their tests (label "load"), scaleout_propagation. The sanitizer
# builds leave them out (they run no test of label "load").
option(ARABESQUE_TOOLS "Build the load, floor, propagation and vector-generating programs" ON)
# Each target's sources compiled in batches of 8 (one translation unit per batch): the heavy
# headers (Beast, Asio, nlohmann_json, tinygltf) are parsed and instantiated once per batch. The
# Makefile's builds use it; a source edited recompiles its batch.
option(ARABESQUE_UNITY "Compile each target's sources in batches (unity build)" OFF)
if(ARABESQUE_UNITY)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(ARABESQUE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ARABESQUE_TSAN)
  # -Wno-tsan: GCC warns at every std::atomic_thread_fence (asio's fenced blocks), which
  # ThreadSanitizer does not model; asio's handler hand-offs also go through its mutexes, which it
  # does model
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -Wno-tsan)
  add_link_options(-fsanitize=thread)
endif()
if(ARABESQUE_FUZZ)
  # Every library gets coverage instrumentation; the fuzz executables add -fsanitize=fuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(nlohmann_json 3.10 REQUIRED)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(GTest REQUIRED)
if(ARABESQUE_BENCH)
  find_package(benchmark REQUIRED)
endif()

enable_testing()
include(GoogleTest)

# arabesque_test(NAME src... LIBS lib... [LABELS l...] [PROPERTIES p v...]): one GoogleTest
# executable, registered with ctest (PROPERTIES: more ctest properties of its tests).
# Tests run with the repository root as working directory so they can read scores/ and proto/.
# Every test shares one precompiled header (GoogleTest, nlohmann_json, GLM, the standard
# containers), parsed once per build instead of once per test; a test whose flags made GCC
# refuse it would compile from the headers as usual.
add_library(arabesque_test_pch OBJECT tests/pch.cpp)
target_link_libraries(arabesque_test_pch PRIVATE GTest::gtest nlohmann_json::nlohmann_json glm::glm)
target_precompile_headers(arabesque_test_pch PRIVATE
  <gtest/gtest.h> <nlohmann/json.hpp> <glm/glm.hpp> <glm/gtc/quaternion.hpp>
  <algorithm> <array> <chrono> <cmath> <map> <memory> <optional> <string> <vector>)
function(arabesque_test name)
  cmake_parse_arguments(T "" "" "LIBS;LABELS;PROPERTIES" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_precompile_headers(${name} REUSE_FROM arabesque_test_pch)
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main GTest::gmock)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                       PROPERTIES LABELS "${T_LABELS}" ${T_PROPERTIES} DISCOVERY_TIMEOUT 60)
endfunction()

# arabesque_fuzzer(NAME src... LIBS lib...): a libFuzzer target, built only with ARABESQUE_FUZZ.
function(arabesque_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  if(ARABESQUE_FUZZ)
    add_executable(${name} ${F_UNPARSED_ARGUMENTS})
    target_link_libraries(${name} PRIVATE ${F_LIBS})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_targets ${name})
  endif()
endfunction()
if(ARABESQUE_FUZZ)
  add_custom_target(fuzz_targets)
endif()

add_subdirectory(engine)
add_subdirectory(proto)
if(ARABESQUE_SERVER)
  add_subdirectory(server)
endif()
add_subdirectory(tests)
