# terrain: procedural maps, the patch database and its scoring, the Embree ray caster and
# the segment fitter (DESIGN.md section 4). The only folder that uses Embree.
add_library(mocapforge_terrain STATIC
  terrain_generate.cc
  terrain_fit.cc
  raycaster.cc
  terrain_fitter.cc
)
target_link_libraries(mocapforge_terrain
  PUBLIC mocapforge_features
  PRIVATE embree)
# terrain_fitter.cc runs its own OpenMP loop over chunks of placements (terrain_fitter.h).
target_link_libraries(mocapforge_terrain PRIVATE OpenMP::OpenMP_CXX)
