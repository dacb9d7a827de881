# inspect: read-only views of inputs, work directories and datasets (inspect, fk export,
# render, verify, dataset statistics, the HTML report). Nothing here writes a work directory
# or a dataset.
add_library(mocapforge_inspect STATIC
  inspect.cc
  fk_export.cc
  verify.cc
  dataset_stats.cc
  html_report.cc
  render.cc
  eval.cc
  eval_measures.cc
  eval_output.cc
)
target_link_libraries(mocapforge_inspect
  PUBLIC mocapforge_pipeline nlohmann_json::nlohmann_json
  PRIVATE OpenMP::OpenMP_CXX)
