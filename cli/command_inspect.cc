// mocapforge inspect FILE.bvh [--json]
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "cli/output.h"
#include "features/profile.h"
#include "inspect/inspect.h"

namespace mocapforge::cli {
namespace {

struct InspectArgs {
  std::string file;
  bool json = false;
  std::string profile;  // "", "auto" or a profile TOML path
};

// The profile as TOML, with what inference assumed as comments above it.
std::string ProfileText(const features::Profile& profile, const features::Skeleton& skeleton) {
  std::string text;
  for (const std::string& note : profile.notes) text += "# note: " + note + "\n";
  return text + features::ProfileToToml(profile, skeleton);
}

int RunInspect(const InspectArgs& args) {
  formats::BvhReader reader;
  auto clip = std::make_unique<pipeline::RawClip>();
  if (Status s = pipeline::LoadRawClip(args.file, &reader, clip.get()); !s.ok()) {
    return ReportError(s);
  }
  features::Profile profile;
  bool have_profile = false;
  if (args.profile.empty() || args.profile == "auto") {
    const Status s = features::InferProfile(clip->skeleton, &profile);
    if (!s.ok() && !args.profile.empty()) return ReportError(s);
    have_profile = s.ok();
  } else {
    if (Status s = features::LoadProfileFile(args.profile, clip->skeleton, &profile); !s.ok()) {
      return ReportError(s);
    }
    have_profile = true;
  }
  const inspect::ClipSummary summary =
      inspect::Summarize(*clip, have_profile ? &profile : nullptr);
  std::string text;
  if (args.json) {
    text = inspect::SummaryToJson(summary, clip->skeleton,
                                   args.profile.empty() ? "" : ProfileText(profile, clip->skeleton));
  } else if (!args.profile.empty()) {
    text = ProfileText(profile, clip->skeleton);  // TOML only, so it can be saved and edited
  } else {
    text = inspect::SummaryToText(summary, clip->skeleton);
  }
  return PrintResult(text);
}

}  // namespace

void AddInspectCommand(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* app = AddSubcommand(
      root, commands, "inspect",
      "Print a BVH file's skeleton tree, joint and channel counts, frames, frame rate, "
      "duration, bounding box and a guess of its length unit",
      [args] { return RunInspect(*args); });
  app->add_option("file", args->file, "BVH file")->required();
  app->add_flag("--json", args->json, "Print a JSON object instead (schema in docs/cli.md)");
  app->add_option("--profile", args->profile,
                  "Print the skeleton profile as TOML: 'auto' infers it from joint names and the "
                  "tree, a path loads and checks a profile file");
}

}  // namespace mocapforge::cli
