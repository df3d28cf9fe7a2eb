# End-to-end tests of the viewer (web-viewer/) in Debian's Chromium (playwright-core, no browser
# download) against the real `arabesque serve`. Needs `npm ci` in web-viewer/ (vendor/) and in
# tests/viewer/ (scripts/setup.sh does both) and /usr/bin/chromium (or CHROMIUM=path).
# Screenshots: tests/artifacts/viewer/*.png. Labels: viewer, node, long.
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME viewer_e2e
           COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/viewer.test.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(viewer_e2e PROPERTIES
    ENVIRONMENT "ARABESQUE_BIN=$<TARGET_FILE:arabesque>"
    LABELS "viewer;node;long" TIMEOUT 300 RUN_SERIAL TRUE)
endif()
