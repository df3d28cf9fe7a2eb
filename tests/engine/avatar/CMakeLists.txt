arabesque_test(avatar_test avatar_test.cpp LIBS engine_avatar engine_skeleton)

# The default avatar written as GLB and checked by the Khronos glTF Validator (tests/node, set up
# by scripts/setup.sh). Nothing reported (--strict: no error, warning or info). Skipped (exit 77) when node or
# the validator package is missing.
add_executable(write_default_avatar write_default_avatar.cpp)
target_link_libraries(write_default_avatar PRIVATE engine_avatar engine_skeleton)
set(_avatar_glb ${CMAKE_CURRENT_BINARY_DIR}/default_avatar.glb)
add_test(NAME avatar_glb_write COMMAND write_default_avatar ${_avatar_glb})
set_tests_properties(avatar_glb_write PROPERTIES FIXTURES_SETUP avatar_glb LABELS "avatar")
find_program(ARABESQUE_NODE node)
if(ARABESQUE_NODE)
  add_test(NAME avatar_glb_validator
           COMMAND ${ARABESQUE_NODE} ${PROJECT_SOURCE_DIR}/tests/node/validate-gltf.mjs --strict
                   ${_avatar_glb})
  set_tests_properties(avatar_glb_validator PROPERTIES FIXTURES_REQUIRED avatar_glb
                       SKIP_RETURN_CODE 77 LABELS "avatar;node")
endif()

# The test rigs (odd_rig.hpp) as files, for the command-line, Node and viewer tests.
add_executable(write_odd_rig write_odd_rig.cpp odd_rig.cpp)
target_link_libraries(write_odd_rig PRIVATE engine_avatar engine_skeleton)
