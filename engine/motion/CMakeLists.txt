# Offline builders (compile.cpp and the files it uses, build.hpp) and the runtime sampler
# (sampler.cpp, plant_legs.cpp) over the data of compiled.hpp.
add_library(engine_motion STATIC
  timing.cpp
  compile.cpp solve_cache.cpp rig.cpp jump.cpp feet_paths.cpp pair.cpp effort_mods.cpp
  fit_mods.cpp heavy_dip.cpp
  sampler.cpp plant_legs.cpp)
target_include_directories(engine_motion PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(engine_motion PUBLIC engine_rules)
