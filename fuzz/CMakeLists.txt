# fuzz: libFuzzer targets, one per reader, each fuzz/<name>_fuzzer.cc with its seed corpus
# fuzz/corpus/<name>/ (fuzz/README.md):
#   bvh        formats/bvh_reader.cc (+ skeleton, FK and the writer's round trip)
#   heightmap  formats/heightmap.cc: text grid, PGM, raw float32 (the first byte picks one)
#   obj        formats/obj_mesh.cc: ParseObj + ValidateTriangleMesh
#   config     formats/config*.cc: LoadConfig from memory, ToToml round trip
#
# Two builds of each target, so the fuzzers never rot (fast_float / simdjson habit):
#  - <name>_fuzz_replay, ALWAYS, with the project's compiler and flags (warnings, and the
#    sanitizers when MOCAPFORGE_SANITIZE is on): the target plus a main() that runs it on
#    files and directories given as arguments. CTest replays the seed corpus with it
#    (<name>_fuzz_seed_replay).
#  - <name>_fuzzer, whenever clang++ is found: the target and the sources it needs, compiled by
#    clang++ -fsanitize=fuzzer,address,undefined into ${CMAKE_CURRENT_BINARY_DIR}/<name>_fuzzer,
#    one object per source in clang_objs/<name>/ (with clang's dependency files) and part of
#    ALL. The main build may use g++; this one never mixes objects with it. Third-party code
#    a reader wraps is compiled in too where it is header-only (toml++), so the fuzzer sees
#    its branches. scripts/fuzz.sh runs it; CTest replays the seeds with it too
#    (<name>_fuzz_seed_libfuzzer).

find_program(CLANGXX NAMES clang++ clang++-14 DOC "clang++ used to build the libFuzzer targets")
if(CLANGXX)
  # Eigen's include directory, from the imported target (fallback: Debian's path).
  get_target_property(_fuzz_eigen_dirs Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT _fuzz_eigen_dirs)
    set(_fuzz_eigen_dirs /usr/include/eigen3)
  endif()
  set(MOCAPFORGE_FUZZ_INCLUDES -I${PROJECT_SOURCE_DIR})
  foreach(_dir IN LISTS _fuzz_eigen_dirs)
    list(APPEND MOCAPFORGE_FUZZ_INCLUDES -isystem ${_dir})
  endforeach()
  set(MOCAPFORGE_FUZZ_FLAGS -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
endif()

# mocapforge_fuzz_target(NAME SOURCES <repo-relative sources the target reaches> LIBS <targets
# the replay driver links> [CLANG_FLAGS <extra compile flags of the clang objects>]
# [CLANG_LIBS <libraries the libFuzzer binary links>]): the two builds and the two seed-replay
# tests of fuzz/NAME_fuzzer.cc.
function(mocapforge_fuzz_target name)
  cmake_parse_arguments(PARSE_ARGV 1 FUZZ "" "" "SOURCES;LIBS;CLANG_FLAGS;CLANG_LIBS")
  set(corpus "${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}")

  # ---- replay driver: normal compiler, always ------------------------------------------------
  add_executable(${name}_fuzz_replay ${name}_fuzzer.cc replay_main.cc)
  target_link_libraries(${name}_fuzz_replay PRIVATE ${FUZZ_LIBS} mocapforge_options)

  # ---- libFuzzer binary: clang++, when available ---------------------------------------------
  set(fuzzer "${CMAKE_CURRENT_BINARY_DIR}/${name}_fuzzer")
  if(CLANGXX)
    set(objects)
    set(objdir "${CMAKE_CURRENT_BINARY_DIR}/clang_objs/${name}")
    foreach(src IN LISTS FUZZ_SOURCES ITEMS fuzz/${name}_fuzzer.cc)
      string(REPLACE "/" "_" obj_name "${src}")
      set(obj "${objdir}/${obj_name}.o")
      add_custom_command(
        OUTPUT "${obj}"
        COMMAND ${CMAKE_COMMAND} -E make_directory "${objdir}"
        COMMAND "${CLANGXX}" ${MOCAPFORGE_FUZZ_FLAGS} ${FUZZ_CLANG_FLAGS} ${MOCAPFORGE_FUZZ_INCLUDES}
                -MD -MF "${obj}.d"
                -c "${PROJECT_SOURCE_DIR}/${src}" -o "${obj}"
        DEPENDS "${PROJECT_SOURCE_DIR}/${src}"
        DEPFILE "${obj}.d"
        COMMENT "clang++ (libFuzzer, ASan, UBSan) ${src} for ${name}_fuzzer"
        VERBATIM)
      list(APPEND objects "${obj}")
    endforeach()
    add_custom_command(
      OUTPUT "${fuzzer}"
      COMMAND "${CLANGXX}" ${MOCAPFORGE_FUZZ_FLAGS} ${objects} ${FUZZ_CLANG_LIBS} -o "${fuzzer}"
      DEPENDS ${objects}
      COMMENT "Linking the libFuzzer target ${name}_fuzzer"
      VERBATIM)
    add_custom_target(${name}_fuzzer ALL DEPENDS "${fuzzer}")
    message(STATUS "mocapforge: building the libFuzzer target ${name}_fuzzer with ${CLANGXX}")
  endif()

  # ---- tests -----------------------------------------------------------------------------------
  if(MOCAPFORGE_TESTS)
    if(MOCAPFORGE_SANITIZE)  # AddressSanitizer reserves terabytes of address space
      add_test(NAME ${name}_fuzz_seed_replay COMMAND ${name}_fuzz_replay "${corpus}")
    else()
      # Under a 192 MiB address-space limit, so a seed that makes a reader allocate far more
      # than its size fails the replay (finding H1: 18 bytes of PGM header asked for 256 MiB).
      add_test(NAME ${name}_fuzz_seed_replay
        COMMAND sh -c "ulimit -v 196608 && exec \"$0\" \"$1\"" $<TARGET_FILE:${name}_fuzz_replay>
                "${corpus}")
    endif()
    set_tests_properties(${name}_fuzz_seed_replay PROPERTIES LABELS fuzz TIMEOUT 120)
    if(CLANGXX)
      # -runs=0 loads the corpus, executes every seed once and exits; nothing is written to it.
      add_test(NAME ${name}_fuzz_seed_libfuzzer COMMAND "${fuzzer}" -runs=0 "${corpus}")
      set_tests_properties(${name}_fuzz_seed_libfuzzer PROPERTIES LABELS fuzz TIMEOUT 120)
    endif()
  endif()
endfunction()

# Everything each target reaches from formats/ and features/ (file_io.cc for the file loaders
# next to the parsers).
mocapforge_fuzz_target(bvh
  SOURCES formats/status.cc formats/bvh_reader.cc formats/bvh_writer.cc formats/file_io.cc
          features/skeleton.cc features/kinematics.cc
  LIBS mocapforge_features)
mocapforge_fuzz_target(heightmap
  SOURCES formats/status.cc formats/heightmap.cc formats/file_io.cc
  LIBS mocapforge_formats)
mocapforge_fuzz_target(obj
  SOURCES formats/status.cc formats/obj_mesh.cc formats/file_io.cc
  LIBS mocapforge_formats)
# The config fuzzer links Debian's libtomlplusplus.so, as the program does, rather than
# compiling toml++ 3.3 header-only: with its debug assertions on, the header-only parser
# aborts on three known upstream defects that the release library turns into ordinary parse
# errors (fuzz/findings/README.md, finding C1). The target is config.cc, which is instrumented.
# (A header-only toml++ install has no library: then it is compiled in.)
get_target_property(_fuzz_toml_lib tomlplusplus::tomlplusplus IMPORTED_LOCATION)
if(_fuzz_toml_lib)
  set(_fuzz_toml_flags -DTOML_HEADER_ONLY=0 -DTOML_SHARED_LIB=1)
else()
  set(_fuzz_toml_lib)
  set(_fuzz_toml_flags)
endif()
mocapforge_fuzz_target(config
  SOURCES formats/status.cc formats/config.cc formats/config_check.cc formats/config_write.cc
          formats/toml_text.cc formats/file_io.cc
  LIBS mocapforge_formats
  CLANG_FLAGS ${_fuzz_toml_flags}
  CLANG_LIBS ${_fuzz_toml_lib})

if(NOT CLANGXX)
  message(STATUS "mocapforge: clang++ not found, building only the fuzz replay drivers")
endif()
