# bench: Google Benchmark programs (bench/README.md has how to run them and the figures).
# Added by the top level only when find_package(benchmark) succeeds. Figures mean something
# only in an optimised build of the libraries too (CMAKE_BUILD_TYPE Release, the default).
add_executable(bvh_bench bvh_bench.cc)
target_link_libraries(bvh_bench PRIVATE mocapforge_features benchmark::benchmark)
# The shared corpus, overridable at run time with the environment variable MOCAPFORGE_CORPUS.
target_compile_definitions(bvh_bench PRIVATE
  MOCAPFORGE_CORPUS_DIR="${PROJECT_SOURCE_DIR}/../shared/corpus")
if(NOT CMAKE_CONFIGURATION_TYPES AND NOT CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo)$")
  message(WARNING "bench: CMAKE_BUILD_TYPE is '${CMAKE_BUILD_TYPE}'; benchmark figures need "
                  "an optimised build (Release)")
endif()
# Other benchmark programs keep their target in a .cmake file of their own beside this one.
if(EXISTS "${CMAKE_CURRENT_LIST_DIR}/terrain_bench.cmake")
  include("${CMAKE_CURRENT_LIST_DIR}/terrain_bench.cmake")
endif()
include("${CMAKE_CURRENT_LIST_DIR}/shard_bench.cmake")
# Comparisons against peer tools (Assimp, numpy, PFNN's numpy fitting): bench/peers/run.sh.
if(EXISTS "${CMAKE_CURRENT_LIST_DIR}/peers/peers.cmake")
  include("${CMAKE_CURRENT_LIST_DIR}/peers/peers.cmake")
endif()
