// The per-clip loop every stage runs (ARCHITECTURE.md): the clips' computation in parallel
// (OpenMP, schedule(dynamic, 1)) or one after another, HDF5 access serialised (SerialisedIo:
// Debian's HDF5 is not thread-safe), progress ticks, results gathered in input order so they
// do not depend on the thread count; then the summary every stage shares: the count of clips
// written, up to date and skipped, the "mocapforge: skipped <id>: <reason>" lines, the
// report merge and --strict. The only place in pipeline/ with OpenMP pragmas for clip loops.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/status.h"
#include "pipeline/report.h"
#include "pipeline/run_options.h"

namespace mocapforge::pipeline {

// What every stage records per clip; each stage's outcome (IngestedClip, LabelledClip, ...)
// adds its figures.
struct ClipOutcome {
  std::string id;
  std::string source;
  bool ok = false;
  bool up_to_date = false;  // nothing was redone for it
  std::string reason;       // one line, when !ok
};

struct ClipLoopSpec {
  std::string_view stage;   // the progress display's name: "ingest", "label", ...
  int units_per_item = 1;   // progress units (clips) per item: 2 for an input and its mirror
  bool parallel = true;     // false: one item after another, each free to use every thread
};

// The threads a loop (or a stage's own parallel work) uses: options.threads, or OpenMP's
// default when it is 0.
int LoopThreads(const RunOptions& options);

// Runs body(i, thread) for every i in [0, n), thread in [0, LoopThreads(options)) identifying
// the calling thread (for per-thread buffers; always 0 when !spec.parallel). Shows progress on
// options.progress; the display ends before the function returns. `body` must not throw.
void RunClipLoop(const RunOptions& options, const ClipLoopSpec& spec, int n,
                 const std::function<void(int i, int thread)>& body);

// Runs `io` under the process-wide HDF5 lock (#pragma omp critical(hdf5)). Every read and write
// of a work-directory file inside a clip loop goes through it.
void SerialisedIo(const std::function<void()>& io);

template <class F>
auto Serialised(F&& io) -> std::invoke_result_t<F&> {
  if constexpr (std::is_void_v<std::invoke_result_t<F&>>) {
    SerialisedIo(io);
  } else {
    std::invoke_result_t<F&> value{};
    SerialisedIo([&] { value = io(); });
    return value;
  }
}

// The loop over items with its outcomes: fn(i, thread, out) appends item i's outcomes (one per
// clip; ingest gives a clip and its mirror) to *out. A non-ok Status from fn fails the whole
// run: later items are not started, and the first failure in item order is returned.
// *outcomes gets every item's outcomes in item order.
template <class Outcome>
Status ForEachClip(const RunOptions& options, const ClipLoopSpec& spec, int n,
                   const std::function<Status(int i, int thread, std::vector<Outcome>* out)>& fn,
                   std::vector<Outcome>* outcomes) {
  std::vector<std::vector<Outcome>> per_item(static_cast<std::size_t>(n));
  std::vector<Status> failures(static_cast<std::size_t>(n));
  std::atomic<bool> stop{false};
  RunClipLoop(options, spec, n, [&](int i, int thread) {
    const std::size_t k = static_cast<std::size_t>(i);
    if (stop.load()) return;
    failures[k] = fn(i, thread, &per_item[k]);
    if (!failures[k].ok()) stop.store(true);
  });
  for (const Status& s : failures) {
    if (!s.ok()) return s;
  }
  outcomes->clear();
  for (std::vector<Outcome>& item : per_item) {
    for (Outcome& o : item) outcomes->push_back(std::move(o));
  }
  return Status::Ok();
}

// Where a stage's part of the report goes (pipeline/report.h).
struct StageReport {
  std::string path;                // WorkReportPath(...)
  std::string stage;               // the report's key: "ingest", "labels", "terrain", "features"
  bool replace_clip_list = false;  // the stage that defines the clip list (ingest)
};

// The summary every clip stage shares. Outcome derives from ClipOutcome; Result has clips, written, up_to_date, skipped, seconds. fields(outcome) gives a clip's figures for
// the report; `extra` adds to the stage summary ({clips, written, up_to_date, skipped,
// seconds}). Prints a skip line per skipped clip (unless quiet), merges the report, and with
// options.strict fails with the first skipped clip's reason.
template <class Outcome, class Result, class Fields>
Status FinishClipStage(const RunOptions& options, const StageReport& where, std::vector<Outcome> outcomes,
                       const Fields& fields, const nlohmann::json& extra,
                       std::chrono::steady_clock::time_point start, Result* result) {
  std::vector<ClipReport> report;
  for (Outcome& c : outcomes) {
    if (!c.ok) {
      ++result->skipped;
      if (!options.quiet) std::fprintf(stderr, "mocapforge: skipped %s: %s\n", c.id.c_str(), c.reason.c_str());
    } else if (c.up_to_date) {
      ++result->up_to_date;
    } else {
      ++result->written;
    }
    report.push_back({c.id, c.source, c.ok, c.reason, fields(c)});
    result->clips.push_back(std::move(c));
  }
  result->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::json summary = {{"clips", result->clips.size()},
                            {"written", result->written},
                            {"up_to_date", result->up_to_date},
                            {"skipped", result->skipped},
                            {"seconds", result->seconds}};
  for (auto it = extra.begin(); it != extra.end(); ++it) summary[it.key()] = it.value();
  if (Status s = MergeReport(where.path, where.stage, summary, report, where.replace_clip_list); !s.ok()) {
    return s;
  }
  if (options.strict && result->skipped > 0) {
    for (const Outcome& c : result->clips) {
      if (!c.ok) return Status::Error(ErrorKind::kBadInput, c.reason);
    }
  }
  return Status::Ok();
}

}  // namespace mocapforge::pipeline
