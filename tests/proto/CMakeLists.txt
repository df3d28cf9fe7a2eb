# proto/: the room WebSocket protocol. The C++ and the JavaScript sides are both tested against
# proto/vectors/.
arabesque_test(proto_quat_test quat_test.cpp LIBS proto)
arabesque_test(proto_pack_quats_test pack_quats_test.cpp LIBS proto)
arabesque_test(proto_frame_test frame_test.cpp LIBS proto)
arabesque_test(proto_messages_test messages_test.cpp LIBS proto)

# The JavaScript decoder (proto/js/arabesque-proto.mjs), with Node's built-in test runner.
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME proto_js COMMAND ${NODE_EXECUTABLE} --test ${PROJECT_SOURCE_DIR}/proto/js/test/)
  set_tests_properties(proto_js PROPERTIES WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} LABELS "js")
else()
  message(WARNING "node not found: the proto_js test is not registered")
endif()

# The defining packer (quat_reference.hpp) is compiled as proto/quat.cpp is: no fused multiply-adds.
set_source_files_properties(quat_test.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
