# pipeline: stages over whole files and datasets; the only layer with parallel loops.
add_library(mocapforge_pipeline STATIC
  raw_clip.cc
  run_options.cc
  clip_loop.cc
  stage_options.cc
  inputs.cc
  clip_files.cc
  report.cc
  ingest.cc
  label.cc
  stages.cc
  terrain_stage.cc
  features_stage.cc
  dataset_files.cc
  dataset_split.cc
  shard_stage.cc
  merge_stats.cc
  slurm_script.cc
)
target_link_libraries(mocapforge_pipeline
  PUBLIC mocapforge_terrain nlohmann_json::nlohmann_json
  PRIVATE OpenMP::OpenMP_CXX)
