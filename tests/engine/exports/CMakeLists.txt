# The exporters (glTF binary, BVH and its reader) and the `arabesque export` / `avatar` commands.
arabesque_test(exports_gltf_test gltf_export_test.cpp LIBS engine_exports LABELS exports)
arabesque_test(exports_bvh_test bvh_export_test.cpp LIBS engine_exports LABELS exports)

if(TARGET arabesque)
  # Exit codes, diagnostics and written files of the commands.
  add_test(NAME exports_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_export_test.sh $<TARGET_FILE:arabesque>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cli_work)
  set_tests_properties(exports_cli PROPERTIES LABELS "exports;cli"
                       ENVIRONMENT "ODD_RIG=$<TARGET_FILE:write_odd_rig>")

  # A duet exported by the command and checked by the Khronos glTF Validator (tests/node, set up
  # by scripts/setup.sh): zero errors required. Skipped (exit 77) when the validator is missing.
  set(_export_glb ${CMAKE_CURRENT_BINARY_DIR}/duet_export.glb)
  add_test(NAME exports_glb_write
           COMMAND arabesque export ${CMAKE_CURRENT_SOURCE_DIR}/data/duet.bmn --format glb
                   -o ${_export_glb})
  set_tests_properties(exports_glb_write PROPERTIES FIXTURES_SETUP export_glb LABELS "exports")
  find_program(ARABESQUE_NODE node)
  if(ARABESQUE_NODE)
    add_test(NAME exports_glb_validator
             COMMAND ${ARABESQUE_NODE} ${PROJECT_SOURCE_DIR}/tests/node/validate-gltf.mjs --strict
                     ${_export_glb})
    set_tests_properties(exports_glb_validator PROPERTIES FIXTURES_REQUIRED export_glb
                         SKIP_RETURN_CODE 77 LABELS "exports;node")

    # The exports read by three.js's GLTFLoader and BVHLoader (tests/node): one skeleton per
    # dancer, each animated; one frame grid; the same world positions from BVH and GLB, and
    # the BVH root where Blender's importer puts it too. Skipped (77) without npm's three.
    add_test(NAME exports_node_loaders
             COMMAND ${ARABESQUE_NODE} ${PROJECT_SOURCE_DIR}/tests/node/exports.test.mjs)
    set_tests_properties(exports_node_loaders PROPERTIES
                         ENVIRONMENT "ARABESQUE_BIN=$<TARGET_FILE:arabesque>"
                         SKIP_RETURN_CODE 77 LABELS "exports;node" TIMEOUT 120)

    # Your own avatar: test rigs exported with --avatar, played by three.js (tests/node), and
    # the export checked by the Khronos validator.
    add_test(NAME exports_node_avatar
             COMMAND ${ARABESQUE_NODE} ${PROJECT_SOURCE_DIR}/tests/node/avatar.test.mjs)
    set_tests_properties(exports_node_avatar PROPERTIES
                         ENVIRONMENT "ARABESQUE_BIN=$<TARGET_FILE:arabesque>;ODD_RIG=$<TARGET_FILE:write_odd_rig>"
                         SKIP_RETURN_CODE 77 LABELS "exports;node" TIMEOUT 120)
    set(_avatar_rig ${CMAKE_CURRENT_BINARY_DIR}/mixamo_rig.gltf)
    set(_avatar_export ${CMAKE_CURRENT_BINARY_DIR}/mixamo_rig_export.glb)
    add_test(NAME exports_avatar_glb_write
             COMMAND bash -c "$<TARGET_FILE:write_odd_rig> mixamo ${_avatar_rig} && $<TARGET_FILE:arabesque> export ${CMAKE_CURRENT_SOURCE_DIR}/data/solo.bmn --avatar ${_avatar_rig} -o ${_avatar_export}")
    set_tests_properties(exports_avatar_glb_write PROPERTIES FIXTURES_SETUP avatar_export
                         LABELS "exports")
    add_test(NAME exports_avatar_glb_validator
             COMMAND ${ARABESQUE_NODE} ${PROJECT_SOURCE_DIR}/tests/node/validate-gltf.mjs --strict
                     ${_avatar_export})
    set_tests_properties(exports_avatar_glb_validator PROPERTIES FIXTURES_REQUIRED avatar_export
                         SKIP_RETURN_CODE 77 LABELS "exports;node")

    # Every bundled score exported and validated: the files a rehearsal room actually gets.
    file(GLOB _bundled CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scores/*.bmn)
    foreach(_score ${_bundled})
      get_filename_component(_name ${_score} NAME_WE)
      set(_glb ${CMAKE_CURRENT_BINARY_DIR}/bundled_${_name}.glb)
      add_test(NAME exports_glb_write.${_name}
               COMMAND arabesque export ${_score} --format glb -o ${_glb})
      set_tests_properties(exports_glb_write.${_name} PROPERTIES FIXTURES_SETUP glb_${_name}
                           LABELS "exports")
      add_test(NAME exports_glb_validator.${_name}
               COMMAND ${ARABESQUE_NODE} ${PROJECT_SOURCE_DIR}/tests/node/validate-gltf.mjs ${_glb})
      set_tests_properties(exports_glb_validator.${_name} PROPERTIES FIXTURES_REQUIRED
                           glb_${_name} SKIP_RETURN_CODE 77 LABELS "exports;node")
    endforeach()
  endif()
endif()

arabesque_test(exports_pose_json_test pose_json_test.cpp LIBS engine_exports LABELS exports)
target_link_libraries(exports_pose_json_test PRIVATE nlohmann_json::nlohmann_json)

# Your own avatar: rigs with other bone names and rest rotations (tests/engine/avatar/odd_rig)
# animated by retargeting, evaluated by glTF's rules.
arabesque_test(exports_avatar_test avatar_export_test.cpp
               ${PROJECT_SOURCE_DIR}/tests/engine/avatar/odd_rig.cpp LIBS engine_exports
               engine_pipeline LABELS exports)
