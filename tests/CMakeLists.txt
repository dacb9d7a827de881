# Tests mirror the source tree. Paths to the shared corpus and the samples are compile-time
# definitions, so tests run from any directory.
include(GoogleTest)
set(MOCAPFORGE_TEST_DEFS
  MOCAPFORGE_CORPUS_DIR="${PROJECT_SOURCE_DIR}/../shared/corpus"
  MOCAPFORGE_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
  MOCAPFORGE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  MOCAPFORGE_BINARY="$<TARGET_FILE:mocapforge>")
add_subdirectory(formats)
add_subdirectory(features)
add_subdirectory(terrain)
add_subdirectory(pipeline)
add_subdirectory(inspect)
add_subdirectory(eval)
add_subdirectory(cli)
add_subdirectory(python)
