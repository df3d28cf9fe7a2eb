# server/: the `arabesque` program (command line now; the rehearsal service in `serve`).
add_library(server_cli STATIC cli/args.cpp cli/check.cpp cli/pose.cpp cli/load.cpp)
target_include_directories(server_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(server_cli PUBLIC engine)

add_executable(arabesque main.cpp)
target_link_libraries(arabesque PRIVATE server_cli)
