# cli: one subcommand per file, thin adapters over pipeline::.
add_executable(mocapforge
  main.cc
  command_inspect.cc
  command_fk.cc
  command_stage.cc
  command_label.cc
  command_contacts.cc
  command_verify.cc
  command_merge_stats.cc
  command_stats.cc
  command_report.cc
  command_render.cc
  command_view.cc
  command_terrain.cc
  command_slurm.cc
  command_eval.cc
  stage_log.cc
  output.cc
)
target_link_libraries(mocapforge PRIVATE mocapforge_inspect CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(mocapforge PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
