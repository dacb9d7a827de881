// mocapforge label CONFIG.toml [--eval] [-j N] [--force] [--strict] [--quiet]
//
// --eval: after labelling, compares the automatic labels of every clip that has annotation
// files beside its BVH (.gait or .labels.csv; .phase) with them and prints, on stdout, per
// clip and over all of them, per-class precision and recall of the gait classes and the mean
// absolute phase difference (cycles); clips without annotations are listed as such.
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/stage_log.h"
#include "pipeline/stages.h"

namespace mocapforge::cli {
namespace {

struct LabelArgs {
  std::string config;
  bool eval = false;
  pipeline::RunOptions options;
};

// One line per class that occurs in the reference or the prediction.
void PrintGaitEval(const features::GaitEval& g, const char* indent) {
  std::printf("%s%-7s %9s %7s %8s %10s\n", indent, "class", "precision", "recall", "support", "predicted");
  for (int k = 0; k < features::kGaitClasses; ++k) {
    const std::size_t c = static_cast<std::size_t>(k);
    if (g.support[c] == 0 && g.predicted[c] == 0) continue;
    std::printf("%s%-7s %9.3f %7.3f %8d %10d\n", indent,
                std::string(formats::ToString(static_cast<formats::GaitClass>(k))).c_str(), g.precision[c],
                g.recall[c], g.support[c], g.predicted[c]);
  }
}

void PrintEvaluation(const pipeline::LabelEvaluation& ev) {
  int annotated = 0;
  for (const pipeline::ClipEvaluation& c : ev.clips) annotated += c.ok && c.annotated();
  std::printf("label --eval: %d of %zu clips have annotation files\n", annotated, ev.clips.size());
  for (const pipeline::ClipEvaluation& c : ev.clips) {
    if (!c.ok) {
      std::printf("%s: not evaluated: %s\n", c.id.c_str(), c.reason.c_str());
      continue;
    }
    if (!c.annotated()) continue;
    std::printf("%s (%d frames)\n", c.id.c_str(), c.frames);
    if (!c.gait_reference.empty()) {
      std::printf("  gait vs %s: %d frames, accuracy %.3f\n", c.gait_reference.c_str(), c.gait_frames,
                  c.gait.accuracy);
      PrintGaitEval(c.gait, "    ");
    }
    if (c.phase_reference) {
      std::printf("  phase vs .phase: mean absolute difference %.4f cycles over %d frames\n",
                  c.phase_mean_abs_diff_cycles, c.phase_frames);
    }
  }
  std::string without;
  int n_without = 0;
  for (const pipeline::ClipEvaluation& c : ev.clips) {
    if (!c.ok || c.annotated()) continue;
    without += (n_without++ ? ", " : "") + c.id;
  }
  if (n_without > 0) std::printf("no annotation files (%d): %s\n", n_without, without.c_str());
  if (ev.gait_clips > 0) {
    std::printf("gait, all annotated frames: %d frames of %d clip%s, accuracy %.3f\n", ev.gait_frames, ev.gait_clips,
                ev.gait_clips == 1 ? "" : "s", ev.gait.accuracy);
    PrintGaitEval(ev.gait, "  ");
  }
  if (ev.phase_clips > 0) {
    std::printf("phase, all annotated frames: mean absolute difference %.4f cycles over %d frames of %d clip%s\n",
                ev.phase_mean_abs_diff_cycles, ev.phase_frames, ev.phase_clips, ev.phase_clips == 1 ? "" : "s");
  }
}

int RunLabelCommand(const LabelArgs& args) {
  return RunStageCommand(args.config, args.options, pipeline::Stage::kLabel, {},
                         [&](const pipeline::PipelineResult& result, const formats::Config& config, int code) {
                           if (!args.eval) return code;
                           pipeline::LabelEvaluation evaluation;
                           if (Status s = pipeline::EvaluateLabels(config, args.options, result.ingest.clips, &evaluation);
                               !s.ok()) {
                             return ReportError(s);
                           }
                           PrintEvaluation(evaluation);
                           return code;
                         });
}

}  // namespace

void AddLabelCommand(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<LabelArgs>();
  CLI::App* app = root.add_subcommand(
      "label", "Label foot contacts, gait and phase of every clip (runs ingest first when needed); "
               "unchanged clips are not redone");
  app->add_option("config", args->config, "Config TOML file")->required();
  app->add_flag("--eval", args->eval,
                "Then compare the automatic labels with the annotation files beside the BVH files "
                "(.gait or .labels.csv: per-class precision and recall; .phase: mean phase "
                "difference) and print the figures on stdout");
  AddRunOptions(app, &args->options);
  commands->push_back({app, [args] { return RunLabelCommand(*args); }});
}

}  // namespace mocapforge::cli
