# Tests of the rehearsal service (server/): unit tests of the pure parts, and the real
# `arabesque serve` on an ephemeral loopback port driven by two independent clients (C++ Beast
# here, Node `ws` in js/). Labels: `server`; `long` for the tests over ~5 s.
find_package(Boost 1.81 REQUIRED)
find_package(Threads REQUIRED)
add_library(server_test_support STATIC support/harness.cpp)
target_include_directories(server_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(server_test_support PUBLIC ARABESQUE_BIN="$<TARGET_FILE:arabesque>")
add_dependencies(server_test_support arabesque)

# The throwaway PostgreSQL cluster (support/pg_cluster.hpp) and ctest's fixture that starts one
# for the run in ${PG_TEST_DIR}: the tests with FIXTURES_REQUIRED pg share it (a database each),
# the ones that stop PostgreSQL start their own.
find_package(PostgreSQL REQUIRED)
add_library(server_test_pg STATIC support/pg_cluster.cpp)
target_include_directories(server_test_pg PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(server_test_pg PUBLIC PostgreSQL::PostgreSQL)
add_executable(pg_fixture support/pg_fixture.cpp)
target_link_libraries(pg_fixture PRIVATE server_test_pg)
# The cluster lives under /tmp, one folder per build folder, not inside the build: PostgreSQL runs
# as the postgres user, which may not be allowed into the folders above it (a home folder, a
# checkout made with mktemp).
string(MD5 _pg_key "${CMAKE_BINARY_DIR}")
string(SUBSTRING "${_pg_key}" 0 12 _pg_key)
set(PG_TEST_DIR /tmp/arabesque-pg-test-${_pg_key})
add_test(NAME server_pg_start COMMAND pg_fixture start ${PG_TEST_DIR})
add_test(NAME server_pg_stop COMMAND pg_fixture stop ${PG_TEST_DIR})
set_tests_properties(server_pg_start PROPERTIES FIXTURES_SETUP pg LABELS server)
set_tests_properties(server_pg_stop PROPERTIES FIXTURES_CLEANUP pg LABELS server)
set(PG_TEST_PROPERTIES FIXTURES_REQUIRED pg ENVIRONMENT ARABESQUE_TEST_PG=${PG_TEST_DIR})
target_link_libraries(server_test_support PUBLIC Boost::headers Threads::Threads proto GTest::gtest
                                                 nlohmann_json::nlohmann_json server_test_pg)

# pg_service_suite(TARGET): the black-box suite TARGET once more, its servers on the PostgreSQL
# store (tests named pg.*; the harness's pg_store_mode()).
function(pg_service_suite target)
  gtest_discover_tests(${target} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} TEST_PREFIX pg.
    PROPERTIES LABELS "server;postgresql" FIXTURES_REQUIRED pg
               ENVIRONMENT "ARABESQUE_TEST_PG=${PG_TEST_DIR};ARABESQUE_TEST_STORE=postgresql"
               SKIP_REGULAR_EXPRESSION "SKIPPED: PostgreSQL"
    DISCOVERY_TIMEOUT 60)
endfunction()

arabesque_test(server_router_test http/router_test.cpp LIBS server_routing nlohmann_json::nlohmann_json LABELS server)
arabesque_test(server_clock_test rooms/clock_test.cpp LIBS server_room_clock LABELS server)
arabesque_test(server_state_codec_test rooms/state_codec_test.cpp LIBS server_service LABELS server)
arabesque_test(server_config_test config_test.cpp LIBS server_service LABELS server)
arabesque_test(server_io_pool_test io_pool_test.cpp LIBS server_service LABELS server)
arabesque_test(server_compiled_test scores/compiled_test.cpp LIBS server_service LABELS server)
arabesque_test(server_alignment_test scores/alignment_test.cpp LIBS server_service LABELS server)
arabesque_test(server_notation_test scores/notation_test.cpp LIBS server_service nlohmann_json::nlohmann_json LABELS server)
arabesque_test(server_store_test storage/store_test.cpp LIBS server_service server_test_pg LABELS server
               PROPERTIES ${PG_TEST_PROPERTIES})
arabesque_test(server_music_store_test storage/music_store_test.cpp LIBS server_service server_test_pg LABELS server
               PROPERTIES ${PG_TEST_PROPERTIES})
arabesque_test(server_avatar_store_test storage/avatar_store_test.cpp LIBS server_service server_test_pg LABELS server
               PROPERTIES ${PG_TEST_PROPERTIES})
arabesque_test(server_api_test http/api_test.cpp LIBS server_test_support server_service LABELS server)
target_compile_definitions(server_api_test PRIVATE ARABESQUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
arabesque_test(server_audio_type_test http/audio_type_test.cpp LIBS server_service LABELS server)
arabesque_test(server_music_test http/music_test.cpp LIBS server_test_support server_service LABELS server)
pg_service_suite(server_music_test)
# the rigs are tests/engine/avatar/odd_rig.hpp's
arabesque_test(server_avatar_test http/avatar_test.cpp ${PROJECT_SOURCE_DIR}/tests/engine/avatar/odd_rig.cpp
               LIBS server_test_support server_service LABELS server)
pg_service_suite(server_avatar_test)
arabesque_test(server_hardening_test http/hardening_test.cpp LIBS server_test_support server_service LABELS "server;long")
arabesque_test(server_tools_api_test http/tools_api_test.cpp LIBS server_test_support server_service LABELS server)
arabesque_test(server_ws_test ws/session_test.cpp LIBS server_test_support server_service LABELS server)
arabesque_test(server_ws_wire_test ws/wire_test.cpp LIBS server_test_support server_service LABELS server)
arabesque_test(server_wire_frame_test ws/wire_frame_test.cpp LIBS server_service LABELS server)
arabesque_test(server_scaleout_test scaleout/instances_test.cpp
               ${PROJECT_SOURCE_DIR}/tests/engine/avatar/odd_rig.cpp
               LIBS server_test_support server_service LABELS "server;postgresql"
               PROPERTIES ${PG_TEST_PROPERTIES})
# make bench-scaleout: control propagation across instances (not a test: figures only)
if(ARABESQUE_TOOLS)
  add_executable(scaleout_propagation scaleout/propagation_bench.cpp)
  target_link_libraries(scaleout_propagation PRIVATE server_test_support)
  # (tests/load defines arabesque-load; both exist whenever the server and the tools are built)
  target_compile_definitions(scaleout_propagation PRIVATE ARABESQUE_LOAD_BIN="$<TARGET_FILE:arabesque-load>")
  add_dependencies(scaleout_propagation arabesque-load)
endif()
foreach(suite server_api_test server_tools_api_test server_ws_test)
  pg_service_suite(${suite})
endforeach()

# The Node client (npm `ws`) and the OpenAPI check (@apidevtools/swagger-parser); needs
# `npm ci` in tests/server (scripts/setup.sh does it).
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  foreach(js rooms openapi)
    add_test(NAME server_js_${js}
             COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/js/${js}.test.mjs
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(server_js_${js} PROPERTIES
      ENVIRONMENT "ARABESQUE_BIN=$<TARGET_FILE:arabesque>"
      LABELS "server;node" TIMEOUT 120)
  endforeach()
  # serve --avatar: a test rig (tests/engine/avatar/write_odd_rig) for every room and export
  add_test(NAME server_js_avatar
           COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/js/avatar.test.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(server_js_avatar PROPERTIES
    ENVIRONMENT "ARABESQUE_BIN=$<TARGET_FILE:arabesque>;ODD_RIG=$<TARGET_FILE:write_odd_rig>"
    LABELS "server;node" TIMEOUT 120)
  # the rooms suite once more on the PostgreSQL store (skipped without the binaries)
  add_test(NAME server_js_rooms_pg
           COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/js/rooms.test.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(server_js_rooms_pg PROPERTIES
    ENVIRONMENT "ARABESQUE_BIN=$<TARGET_FILE:arabesque>;ARABESQUE_TEST_STORE=postgresql;ARABESQUE_TEST_PG=${PG_TEST_DIR}"
    FIXTURES_REQUIRED pg LABELS "server;node;postgresql" TIMEOUT 120)
  if(NOT EXISTS /usr/lib/postgresql/15/bin/psql)
    set_tests_properties(server_js_rooms_pg PROPERTIES DISABLED TRUE)
  endif()
endif()
