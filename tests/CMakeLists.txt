# Tests mirror the source tree. Paths to the test corpus (tests/data/corpus: the real
# captures the tests read, part of the repository) and the samples are compile-time
# definitions, so tests run from any directory and a clone needs nothing beside it.
include(GoogleTest)
set(MOCAPFORGE_TEST_DEFS
  MOCAPFORGE_CORPUS_DIR="${PROJECT_SOURCE_DIR}/tests/data/corpus"
  MOCAPFORGE_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/samples"
  MOCAPFORGE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  MOCAPFORGE_BINARY="$<TARGET_FILE:mocapforge>")
add_subdirectory(formats)
add_subdirectory(features)
add_subdirectory(terrain)
add_subdirectory(pipeline)
add_subdirectory(inspect)
add_subdirectory(view)
add_subdirectory(eval)
add_subdirectory(cli)
add_subdirectory(python)
add_subdirectory(slurm)
add_subdirectory(layering)
add_subdirectory(docs)
