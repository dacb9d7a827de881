# features: skeletons, kinematics and the per-frame quantities computed from them.
add_library(mocapforge_features STATIC
  skeleton.cc
  kinematics.cc
  units.cc
  canonical.cc
  contacts.cc
  phase.cc
  root_frame.cc
  layout.cc
  rows.cc
  norm_stats.cc
  joint_names.cc
  profile.cc
  profile_infer.cc
  gait.cc
)
target_link_libraries(mocapforge_features
  PUBLIC mocapforge_formats Eigen3::Eigen)
target_link_libraries(mocapforge_features PRIVATE nlohmann_json::nlohmann_json)
