# Peer comparisons (bench/peers/run.sh, bench/README.md "Against peers"). include()d from
# bench/CMakeLists.txt. assimp_bvh is built only when Debian's libassimp-dev is installed
# (run.sh installs it); it links Assimp and nothing of mocapforge.
add_executable(mocapforge_bvh ${CMAKE_CURRENT_LIST_DIR}/mocapforge_bvh.cc)
target_link_libraries(mocapforge_bvh PRIVATE mocapforge_formats)
add_executable(terrain_peer ${CMAKE_CURRENT_LIST_DIR}/terrain_peer.cc)
target_link_libraries(terrain_peer PRIVATE mocapforge_terrain mocapforge_test_support)
find_package(assimp 5 QUIET)
if(assimp_FOUND)
  add_executable(assimp_bvh ${CMAKE_CURRENT_LIST_DIR}/assimp_bvh.cc)
  target_link_libraries(assimp_bvh PRIVATE mocapforge_options assimp::assimp)
else()
  message(STATUS "bench/peers: Assimp not found (Debian: libassimp-dev), no assimp_bvh")
endif()
