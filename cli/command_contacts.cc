// mocapforge contacts CONFIG.toml [--velocity V] [--height H] [--min-duration S]
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "cli/stage_log.h"

namespace mocapforge::cli {
namespace {

struct ContactsArgs {
  std::string config;
  pipeline::RunOptions options;
  pipeline::ContactOverrides overrides;
};

int RunContactsCommand(const ContactsArgs& args) {
  return RunStageCommand(
      args.config, args.options, pipeline::Stage::kLabel, args.overrides,
      [&](const pipeline::PipelineResult&, const formats::Config& config, int code) {
        const formats::LabelsConfig used = pipeline::EffectiveLabels(config.labels, args.overrides);
        if (args.overrides.velocity_mps || args.overrides.height_m || args.overrides.min_duration_s) {
          std::fprintf(stderr,
                       "contacts: thresholds used: velocity %g m/s, height %g m, min contact %g s, min gap %g s "
                       "(the config's [labels] keep their values; set them there to keep these)\n",
                       used.contact_velocity_mps, used.contact_height_m, used.min_contact_s, used.min_gap_s);
        }
        return code;
      });
}

}  // namespace

void AddContactsCommand(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<ContactsArgs>();
  CLI::App* app = root.add_subcommand(
      "contacts", "Regenerate the contact labels with new thresholds, and what depends on them, "
                  "without re-ingesting; prints per clip the contact values changed and each "
                  "foot's duty factor");
  app->add_option("config", args->config, "Config TOML file")->required();
  app->add_option("--velocity", args->overrides.velocity_mps, "Contact speed threshold, m/s (heel and toe)")
      ->check(CLI::PositiveNumber);
  app->add_option("--height", args->overrides.height_m, "Contact height threshold, m (heel and toe)")
      ->check(CLI::PositiveNumber);
  app->add_option("--min-duration", args->overrides.min_duration_s,
                  "Minimum contact and gap duration, s")
      ->check(CLI::NonNegativeNumber);
  AddRunOptions(app, &args->options);
  commands->push_back({app, [args] { return RunContactsCommand(*args); }});
}

}  // namespace mocapforge::cli
