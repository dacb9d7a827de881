# inspect: read-only views of inputs, work directories and datasets (inspect, fk export,
# render, verify, dataset statistics, the HTML report, the clip viewer, eval). Nothing here writes a work directory
# or a dataset.
add_library(mocapforge_inspect STATIC
  inspect.cc
  fk_export.cc
  verify.cc
  dataset_stats.cc
  html_report.cc
  render.cc
  render_svg.cc
  render_top_down.cc
  render_side_view.cc
  render_load.cc
  view.cc
  view_page_js.cc
  eval.cc
  eval_measures.cc
  eval_output.cc
)
target_link_libraries(mocapforge_inspect
  PUBLIC mocapforge_pipeline nlohmann_json::nlohmann_json
  PRIVATE OpenMP::OpenMP_CXX)
