# Support code shared by the tests and the benchmarks (added by the top level when either is
# built): synthetic walks for terrain fitting. Header-only helpers (temp_dir.h) need no target.
add_library(mocapforge_test_support STATIC synthetic_walk.cc)
target_link_libraries(mocapforge_test_support PUBLIC mocapforge_terrain)
