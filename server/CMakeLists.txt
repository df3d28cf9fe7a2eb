# server/: the `arabesque` program (command line, and the rehearsal service in `serve`).
add_library(server_cli STATIC cli/args.cpp cli/check.cpp cli/pose.cpp cli/load.cpp cli/export.cpp)
target_include_directories(server_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(server_cli PUBLIC engine)

find_package(Boost 1.81 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)

# server_routing: HTTP routing without any I/O (the fuzz build compiles router.cpp directly).
add_library(server_routing STATIC http/router.cpp)
target_include_directories(server_routing PUBLIC ${PROJECT_SOURCE_DIR})

# server_room_clock: a room's playback clock and control semantics, proto only (fuzzed too).
add_library(server_room_clock STATIC rooms/clock.cpp)
target_include_directories(server_room_clock PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(server_room_clock PUBLIC proto)

# The OpenAPI document, embedded as bytes (re-generated when openapi.json changes).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${CMAKE_CURRENT_SOURCE_DIR}/http/openapi.json)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/http/openapi.json ARABESQUE_OPENAPI_HEX HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," ARABESQUE_OPENAPI_BYTES
       "${ARABESQUE_OPENAPI_HEX}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/openapi_json.cpp.in
     "// Generated from server/http/openapi.json by server/CMakeLists.txt.\n"
     "#include <string_view>\nnamespace server::http {\nnamespace {\n"
     "constexpr char kBytes[] = {${ARABESQUE_OPENAPI_BYTES}};\n}\n"
     "extern const std::string_view kOpenApiJson;\n"
     "const std::string_view kOpenApiJson(kBytes, sizeof kBytes);\n}\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/openapi_json.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/openapi_json.cpp COPYONLY)

# server_service: the rehearsal service (Beast HTTP + WebSocket, SQLite, rooms).
add_library(server_service STATIC
  config.cpp io_pool.cpp metrics.cpp service.cpp server.cpp
  storage/store.cpp scores/compiled.cpp rooms/room.cpp rooms/registry.cpp
  http/api.cpp http/session.cpp ws/session.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/openapi_json.cpp)
target_include_directories(server_service PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(server_service PRIVATE ARABESQUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(server_service
  PUBLIC server_routing server_room_clock engine proto Boost::headers SQLite::SQLite3
         Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)

# The service's event loop. asio's io_uring backend submits a shard's writes in batches (one
# io_uring_enter per up to 128 sends instead of one sendmsg each): about 30 % less service CPU per
# streamed frame on the reference machine (README, Streaming). It needs liburing and a host that
# allows io_uring; Docker's default seccomp profile does not, so docker/ builds with OFF.
# AUTO (the default) picks io_uring when liburing is installed and a probe can open a ring here.
set(ARABESQUE_IO_URING AUTO CACHE STRING "The service's event loop: ON (io_uring), OFF (epoll) or AUTO")
set_property(CACHE ARABESQUE_IO_URING PROPERTY STRINGS AUTO ON OFF)
find_library(URING_LIBRARY uring)
find_path(URING_INCLUDE_DIR liburing.h)
set(use_io_uring OFF)
if(ARABESQUE_IO_URING STREQUAL "ON")
  if(NOT URING_LIBRARY OR NOT URING_INCLUDE_DIR)
    message(FATAL_ERROR "ARABESQUE_IO_URING=ON needs liburing (Debian: liburing-dev)")
  endif()
  set(use_io_uring ON)
elseif(ARABESQUE_IO_URING STREQUAL "AUTO" AND URING_LIBRARY AND URING_INCLUDE_DIR)
  try_run(uring_probe_runs uring_probe_builds ${CMAKE_CURRENT_BINARY_DIR}/io_uring_probe
          ${CMAKE_CURRENT_SOURCE_DIR}/io_uring_probe.cpp
          CMAKE_FLAGS "-DINCLUDE_DIRECTORIES=${URING_INCLUDE_DIR}"
          LINK_LIBRARIES ${URING_LIBRARY})
  if(uring_probe_builds AND uring_probe_runs EQUAL 0)
    set(use_io_uring ON)
  endif()
elseif(NOT ARABESQUE_IO_URING MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "ARABESQUE_IO_URING must be AUTO, ON or OFF, not ${ARABESQUE_IO_URING}")
endif()
if(use_io_uring)
  message(STATUS "arabesque: the service's event loop is io_uring (ARABESQUE_IO_URING=${ARABESQUE_IO_URING})")
  # PUBLIC: every translation unit that includes asio and links the service must agree.
  target_compile_definitions(server_service PUBLIC BOOST_ASIO_HAS_IO_URING BOOST_ASIO_DISABLE_EPOLL)
  target_include_directories(server_service PUBLIC ${URING_INCLUDE_DIR})
  target_link_libraries(server_service PUBLIC ${URING_LIBRARY})
endif()
set(use_io_uring ${use_io_uring} PARENT_SCOPE)  # tests/server checks the choice took effect
if(NOT use_io_uring)
  message(STATUS "arabesque: the service's event loop is epoll (ARABESQUE_IO_URING=${ARABESQUE_IO_URING})")
endif()

add_executable(arabesque main.cpp)
target_link_libraries(arabesque PRIVATE server_cli server_service)
