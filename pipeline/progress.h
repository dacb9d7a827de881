// Progress of a pipeline run, reported by the stages to whoever shows it (cli/stage_log.h
// draws it on stderr). A stage calls Begin once, Advance as clips finish (from any thread:
// implementations are thread-safe), and End. A null sink means no progress is shown.
#pragma once

#include <string_view>

namespace mocapforge::pipeline {

class ProgressSink {
 public:
  virtual ~ProgressSink() = default;
  // `stage` is the stage's name ("ingest", "label", "terrain", "features", "shards"); `total`
  // the number of units (clips) it will work through; `unit` their name, plural ("clips").
  virtual void Begin(std::string_view stage, int total, std::string_view unit) = 0;
  // `done` more units finished. Thread-safe.
  virtual void Advance(int done) = 0;
  virtual void End() = 0;
};

// Calls Begin on construction and End on destruction; a null sink is ignored.
class ProgressScope {
 public:
  ProgressScope(ProgressSink* sink, std::string_view stage, int total, std::string_view unit = "clips")
      : sink_(sink) {
    if (sink_ != nullptr) sink_->Begin(stage, total, unit);
  }
  ~ProgressScope() {
    if (sink_ != nullptr) sink_->End();
  }
  ProgressScope(const ProgressScope&) = delete;
  ProgressScope& operator=(const ProgressScope&) = delete;
  void Advance(int done = 1) const {
    if (sink_ != nullptr) sink_->Advance(done);
  }

 private:
  ProgressSink* sink_;
};

// Advances a scope by `units` when it goes out of scope: one per loop iteration, however the
// iteration ends (`continue` on a skipped clip included).
class ProgressTick {
 public:
  explicit ProgressTick(const ProgressScope& scope, int units = 1) : scope_(scope), units_(units) {}
  ~ProgressTick() { scope_.Advance(units_); }
  ProgressTick(const ProgressTick&) = delete;
  ProgressTick& operator=(const ProgressTick&) = delete;

 private:
  const ProgressScope& scope_;
  int units_;
};

}  // namespace mocapforge::pipeline
