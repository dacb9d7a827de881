#include "pipeline/clip_loop.h"

#include <omp.h>

#include "pipeline/progress.h"

namespace mocapforge::pipeline {

int LoopThreads(const RunOptions& options) {
  return options.threads > 0 ? options.threads : omp_get_max_threads();
}

void RunClipLoop(const RunOptions& options, const ClipLoopSpec& spec, int n,
                 const std::function<void(int i, int thread)>& body) {
  // Also the default of any later parallel region of the run (the shard stage's).
  if (options.threads > 0) omp_set_num_threads(options.threads);
  const ProgressScope progress(options.progress, spec.stage, n * spec.units_per_item);
  if (!spec.parallel) {
    for (int i = 0; i < n; ++i) {
      body(i, 0);
      progress.Advance(spec.units_per_item);
    }
    return;
  }
  const int threads = LoopThreads(options);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int i = 0; i < n; ++i) {
    body(i, omp_get_thread_num());
    progress.Advance(spec.units_per_item);
  }
}

void SerialisedIo(const std::function<void()>& io) {
#pragma omp critical(hdf5)
  io();
}

}  // namespace mocapforge::pipeline
