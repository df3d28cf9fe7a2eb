# proto/: the room WebSocket protocol (see proto/README.md): quaternion packing, the binary room
# frame, the JSON messages. No networking here; the server and the viewer use it.
add_library(proto STATIC quat.cpp pack_quats.cpp frame.cpp messages.cpp)
target_include_directories(proto PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(proto PUBLIC nlohmann_json::nlohmann_json)

# Regenerates proto/vectors/ (run it from the repository root: proto_make_vectors proto/vectors).
if(ARABESQUE_TOOLS)
  add_executable(proto_make_vectors tools/make_vectors.cpp)
  target_link_libraries(proto_make_vectors PRIVATE proto)
endif()

# The rotation bytes must not depend on whether the target fuses multiply-adds; the packer
# reads no errno (its square root is of a positive sum).
set_source_files_properties(quat.cpp pack_quats.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
