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
  # serve --avatar: a test rig drawn by the page, its hands and feet where the engine put them
  add_test(NAME viewer_avatar
           COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/avatar.test.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(viewer_avatar PROPERTIES
    ENVIRONMENT "ARABESQUE_BIN=$<TARGET_FILE:arabesque>;ODD_RIG=$<TARGET_FILE:write_odd_rig>"
    LABELS "viewer;node" TIMEOUT 120 RUN_SERIAL TRUE)
endif()

# Key poses of every bundled score drawn from the audience and the side with the default
# avatar, each picture checked (tests/viewer/poses.test.mjs). In ctest one key pose per score
# (the middle one): 16 pictures, 80-95 s on the shared two-core machine; every key pose (250
# pictures, about ten minutes):
#   ARABESQUE_POSES=all ARABESQUE_POSE_ARTIFACTS=build/artifacts/poses \
#   ARABESQUE_BIN=build/server/arabesque node --test tests/viewer/poses.test.mjs
# Pictures: build/artifacts/poses/*.png (the ctest run), tests/artifacts/poses/ by default.
if(NODE_EXECUTABLE)
  add_test(NAME viewer_poses
           COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/poses.test.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(viewer_poses PROPERTIES
    ENVIRONMENT "ARABESQUE_BIN=$<TARGET_FILE:arabesque>;ARABESQUE_POSES=1;ARABESQUE_POSE_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts/poses"
    LABELS "viewer;node;long;avatar" TIMEOUT 240 RUN_SERIAL TRUE)
endif()

# The page's modules that need no browser (web-viewer/js: timeline, playback, notation and the
# stave's layout, the signals, the throttle, the loop range, the labels), with Node's runner.
if(NODE_EXECUTABLE)
  add_test(NAME viewer_unit COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/unit/)
  set_tests_properties(viewer_unit PROPERTIES WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} LABELS "js")
endif()

# The rehearsal page as a dancer uses it (tests/viewer/rehearsal.test.mjs): no layout move while
# playing, the dancer's size on the stage, close-ups and pinch, duet labels and views, no draw
# while paused, the count-in's tempo under a 4x CPU throttle, the Benesh stave of every bundled
# score, the controls' words, the manifest, the offline service worker. Pictures:
# build/artifacts/rehearsal/*.png. In ctest the layout and framing checks (the whole piece framed,
# a solo and two duets) run at 1024x768 and 768x1024 and the staves of three scores (01, 04, 08);
# `make rehearsal` runs all five sizes and every score's stave.
if(NODE_EXECUTABLE)
  add_test(NAME viewer_rehearsal
           COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/rehearsal.test.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(viewer_rehearsal PROPERTIES
    ENVIRONMENT "ARABESQUE_BIN=$<TARGET_FILE:arabesque>;ARABESQUE_REHEARSAL_ARTIFACTS=${CMAKE_BINARY_DIR}/artifacts/rehearsal;ARABESQUE_REHEARSAL_SIZES=1024x768,768x1024;ARABESQUE_REHEARSAL_SCORES=01,04,08"
    LABELS "viewer;node;long" TIMEOUT 600 RUN_SERIAL TRUE)
endif()

# The room's sound (tests/viewer/music.test.mjs): a conductor and two viewers with the music
# scripts/make-music.py synthesises for score 03, the audio against the frames after play, a
# seek, a loop's wrap and tempo 0.75; the room's music_aloud and a tablet's own switch; the
# metronome's clicks on the counts. `make music-drift` adds 60 s of playback, `make music-bench`
# 5 minutes.
if(NODE_EXECUTABLE)
  add_test(NAME viewer_music
           COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/music.test.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(viewer_music PROPERTIES
    ENVIRONMENT "ARABESQUE_BIN=$<TARGET_FILE:arabesque>"
    LABELS "viewer;node;long" TIMEOUT 180 RUN_SERIAL TRUE)
endif()
