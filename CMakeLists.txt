# mocapforge: BVH motion capture -> normalised HDF5 training shards.
# Layers (one library target per folder, dependencies one way):
#   cli -> inspect -> pipeline -> terrain -> features -> formats
cmake_minimum_required(VERSION 3.25)
project(mocapforge VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MOCAPFORGE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MOCAPFORGE_WERROR "Treat warnings as errors" OFF)
option(MOCAPFORGE_TESTS "Build the tests" ON)
option(MOCAPFORGE_BENCH "Build the benchmarks (needs Google Benchmark)" ON)
option(MOCAPFORGE_FUZZ "Build the libFuzzer targets with clang++ when it is available" ON)

# Warnings and sanitizers apply to our targets only, through this interface target.
add_library(mocapforge_options INTERFACE)
target_compile_options(mocapforge_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wcast-align -Wunused -Woverloaded-virtual -Wnull-dereference
  -Wdouble-promotion -Wformat=2)
if(MOCAPFORGE_WERROR)
  target_compile_options(mocapforge_options INTERFACE -Werror)
endif()
if(MOCAPFORGE_SANITIZE)
  target_compile_options(mocapforge_options INTERFACE -fsanitize=address,undefined
    -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(mocapforge_options INTERFACE -fsanitize=address,undefined)
endif()
# Includes are rooted at the repository root: #include "formats/bvh.h".
target_include_directories(mocapforge_options INTERFACE ${PROJECT_SOURCE_DIR})
target_compile_definitions(mocapforge_options INTERFACE
  MOCAPFORGE_VERSION="${PROJECT_VERSION}")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(embree 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_subdirectory(formats)
add_subdirectory(features)
add_subdirectory(terrain)
add_subdirectory(pipeline)
add_subdirectory(inspect)
add_subdirectory(cli)

if(MOCAPFORGE_TESTS OR MOCAPFORGE_BENCH)
  add_subdirectory(tests/support)
endif()
if(MOCAPFORGE_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(MOCAPFORGE_FUZZ)
  add_subdirectory(fuzz)
endif()
if(MOCAPFORGE_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
