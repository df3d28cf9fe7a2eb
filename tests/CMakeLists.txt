# One test file per header, in a folder that mirrors the source tree.
add_subdirectory(engine)
add_subdirectory(proto)
add_subdirectory(fuzz)
if(ARABESQUE_BENCH)
  add_subdirectory(bench)
endif()
