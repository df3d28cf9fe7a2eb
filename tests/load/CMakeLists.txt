# The load generator (arabesque-load), its figures' unit test, the Node peer it is compared
# with (node-peer/), and a short bounded run of both inside ctest (load_smoke). The long
# capacity run is `make load` (scripts/capacity.sh), never part of ctest.
find_package(Boost 1.81 REQUIRED)
find_package(Threads REQUIRED)
add_library(load_figures STATIC stats.cpp proc.cpp)
target_include_directories(load_figures PUBLIC ${PROJECT_SOURCE_DIR})

add_executable(arabesque-load main.cpp)
target_link_libraries(arabesque-load PRIVATE load_figures proto Boost::headers Threads::Threads
                                             nlohmann_json::nlohmann_json)

# arabesque-floor: the minimal fan-out the service is measured against (floor/floor.cpp); its
# batched variant (--uring) needs liburing (Debian: liburing-dev).
add_executable(arabesque-floor floor/floor.cpp)
target_link_libraries(arabesque-floor PRIVATE Boost::headers nlohmann_json::nlohmann_json)
find_library(LIBURING_LIBRARY uring)
find_path(LIBURING_INCLUDE_DIR liburing.h)
if(LIBURING_LIBRARY AND LIBURING_INCLUDE_DIR)
  target_compile_definitions(arabesque-floor PRIVATE ARABESQUE_HAVE_LIBURING)
  target_include_directories(arabesque-floor PRIVATE ${LIBURING_INCLUDE_DIR})
  target_link_libraries(arabesque-floor PRIVATE ${LIBURING_LIBRARY})
endif()

arabesque_test(load_stats_test stats_test.cpp LIBS load_figures LABELS load)
arabesque_test(load_proc_test proc_test.cpp LIBS load_figures LABELS load)

# Needs `npm ci` in tests/load/node-peer (scripts/setup.sh does it).
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME load_smoke
           COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/load.test.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(load_smoke PROPERTIES
    ENVIRONMENT "ARABESQUE_BIN=$<TARGET_FILE:arabesque>;ARABESQUE_LOAD_BIN=$<TARGET_FILE:arabesque-load>"
    LABELS "load;node" TIMEOUT 180 RUN_SERIAL TRUE)
endif()
