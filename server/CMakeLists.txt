# server/: the `arabesque` program (command line, and the rehearsal service in `serve`).
add_library(server_cli STATIC cli/args.cpp cli/check.cpp cli/pose.cpp cli/load.cpp cli/export.cpp)
target_include_directories(server_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(server_cli PUBLIC engine)

find_package(Boost 1.81 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(PostgreSQL REQUIRED)  # libpq (Debian: libpq-dev)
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
     "constexpr char kOpenApiBytes[] = {${ARABESQUE_OPENAPI_BYTES}};\n}\n"
     "extern const std::string_view kOpenApiJson;\n"
     "const std::string_view kOpenApiJson(kOpenApiBytes, sizeof kOpenApiBytes);\n}\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/openapi_json.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/openapi_json.cpp COPYONLY)

# The room protocol's JavaScript decoder, embedded as bytes and served to the page at
# /proto/arabesque-proto.mjs: the page runs the decoder of the proto/ this program was built from.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/proto/js/arabesque-proto.mjs)
file(READ ${PROJECT_SOURCE_DIR}/proto/js/arabesque-proto.mjs ARABESQUE_PROTO_JS_HEX HEX)
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," ARABESQUE_PROTO_JS_BYTES
       "${ARABESQUE_PROTO_JS_HEX}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/proto_js.cpp.in
     "// Generated from proto/js/arabesque-proto.mjs by server/CMakeLists.txt.\n"
     "#include <string_view>\nnamespace server::http {\nnamespace {\n"
     "constexpr char kProtoJsBytes[] = {${ARABESQUE_PROTO_JS_BYTES}};\n}\n"
     "extern const std::string_view kProtoJs;\n"
     "const std::string_view kProtoJs(kProtoJsBytes, sizeof kProtoJsBytes);\n}\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/proto_js.cpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/proto_js.cpp COPYONLY)

# server_service: the rehearsal service (Beast HTTP + WebSocket, SQLite or PostgreSQL, rooms).
add_library(server_service STATIC
  config.cpp io_pool.cpp metrics.cpp process_metrics.cpp service.cpp server.cpp
  storage/sqlite_store.cpp storage/music_sqlite.cpp storage/avatar_sqlite.cpp storage/pg_common.cpp storage/pg_store.cpp
  storage/pg_rooms.cpp scale_out.cpp migrate.cpp rooms/state_codec.cpp
  scores/compiled.cpp scores/alignment.cpp scores/notation.cpp scores/volume.cpp rooms/room.cpp rooms/registry.cpp
  http/api.cpp http/music_api.cpp http/avatar_api.cpp http/audio_type.cpp http/listener.cpp http/session.cpp http/sha256.cpp ws/session.cpp
  ws/frame_stream.cpp ws/wire_frame.cpp ws/send_batch.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/openapi_json.cpp ${CMAKE_CURRENT_BINARY_DIR}/proto_js.cpp)
target_include_directories(server_service PUBLIC ${PROJECT_SOURCE_DIR})
# liburing (Debian: liburing-dev): the room ticks' batched frame sends (ws/send_batch.*);
# without it every socket sends on its own.
find_library(LIBURING_LIBRARY uring)
find_path(LIBURING_INCLUDE_DIR liburing.h)
if(LIBURING_LIBRARY AND LIBURING_INCLUDE_DIR)
  set_source_files_properties(ws/send_batch.cpp PROPERTIES COMPILE_DEFINITIONS ARABESQUE_HAVE_LIBURING)
  target_include_directories(server_service PRIVATE ${LIBURING_INCLUDE_DIR})
  target_link_libraries(server_service PRIVATE ${LIBURING_LIBRARY})
endif()
set_source_files_properties(metrics.cpp PROPERTIES COMPILE_DEFINITIONS
  "ARABESQUE_VERSION=\"${PROJECT_VERSION}\";ARABESQUE_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")
target_compile_definitions(server_service PRIVATE ARABESQUE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(server_service
  PUBLIC server_routing server_room_clock engine proto Boost::headers SQLite::SQLite3 PostgreSQL::PostgreSQL
         Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)

add_executable(arabesque main.cpp)
target_link_libraries(arabesque PRIVATE server_cli server_service)
