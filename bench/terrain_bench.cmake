# Terrain ray casting and fitting benchmarks (bench/terrain_bench.cc). include()d from
# bench/CMakeLists.txt: include(${CMAKE_CURRENT_LIST_DIR}/terrain_bench.cmake)
add_executable(terrain_bench ${CMAKE_CURRENT_LIST_DIR}/terrain_bench.cc)
target_link_libraries(terrain_bench PRIVATE mocapforge_pipeline mocapforge_test_support benchmark::benchmark)
# The shared corpus (one benchmark fits real segments of cmu/01_01.bvh), overridable at run
# time with the environment variable MOCAPFORGE_CORPUS.
target_compile_definitions(terrain_bench PRIVATE
  MOCAPFORGE_CORPUS_DIR="${CMAKE_CURRENT_LIST_DIR}/../../shared/corpus")
