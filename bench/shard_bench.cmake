# Shard write throughput, plain vs HDF5's gzip filter vs chunks compressed on 1 and N threads
# (bench/shard_bench.cc; a plain program, not Google Benchmark). include()d from
# tests/pipeline/shards_tests.cmake and from bench/CMakeLists.txt, whichever comes first.
if(NOT TARGET shard_bench)
  add_executable(shard_bench ${CMAKE_CURRENT_LIST_DIR}/shard_bench.cc)
  target_link_libraries(shard_bench PRIVATE mocapforge_pipeline OpenMP::OpenMP_CXX)
  target_compile_definitions(shard_bench PRIVATE
    MOCAPFORGE_CORPUS_DIR="${CMAKE_CURRENT_LIST_DIR}/../../shared/corpus")
endif()
