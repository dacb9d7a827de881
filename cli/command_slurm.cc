// mocapforge slurm CONFIG.toml --partitions N [--sbatch-option OPT]... [-o FILE] [--submit]
// [--mocapforge PATH]: the partitioned build as a Slurm job chain (pipeline/slurm_script.h),
// printed, written to FILE, or written and submitted with sbatch (the job ids on stdout).
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <system_error>

#include "cli/commands.h"
#include "formats/file_io.h"
#include "pipeline/slurm_script.h"

extern char** environ;

namespace mocapforge::cli {
namespace {

namespace fs = std::filesystem;

struct SlurmArgs {
  std::string config;
  int partitions = 0;
  std::vector<std::string> sbatch_options;
  std::string output;      // "" = stdout, unless --submit
  bool submit = false;
  std::string mocapforge;  // "" = this binary
};

std::string Absolute(const std::string& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  return ec ? path : absolute.lexically_normal().string();
}

// The running binary's path (/proc/self/exe), else "mocapforge" (found on the nodes' PATH).
std::string ThisBinary() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("mocapforge") : self.string();
}

std::string CommandLine(const SlurmArgs& args) {
  std::string line = "mocapforge slurm " + pipeline::ShellWord(args.config) + " --partitions " +
                     std::to_string(args.partitions);
  for (const std::string& option : args.sbatch_options) line += " --sbatch-option=" + pipeline::ShellWord(option);
  if (!args.output.empty()) line += " -o " + pipeline::ShellWord(args.output);
  return line;
}

// Runs `/bin/bash script`, which submits the chain and prints the job ids; the exit code of
// DESIGN.md section 9 (2 when the script finds no sbatch, 4 when sbatch fails).
int SubmitScript(const std::string& script) {
  const char* argv[] = {"/bin/bash", script.c_str(), nullptr};
  pid_t pid = 0;
  if (::posix_spawn(&pid, argv[0], nullptr, nullptr, const_cast<char* const*>(argv), environ) != 0) {
    std::fprintf(stderr, "mocapforge: error: slurm: cannot run /bin/bash to submit %s\n", script.c_str());
    return 4;
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) {
    return ReportError(Status::Error(ErrorKind::kInternal, "slurm: submitting " + script + " was interrupted"));
  }
  if (WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "mocapforge: error: slurm: submitting %s failed (exit code %d; see above)\n",
                 script.c_str(), WEXITSTATUS(status));
    return WEXITSTATUS(status) == 2 ? 2 : 4;
  }
  return 0;
}

int RunSlurm(const SlurmArgs& args) {
  formats::Config config;
  if (!LoadConfigOrReport(args.config, &config)) return 2;
  pipeline::SlurmScriptOptions options;
  options.mocapforge = args.mocapforge.empty() ? ThisBinary() : Absolute(args.mocapforge);
  options.config = Absolute(args.config);
  options.output_dir = Absolute(config.output.dir);
  options.partitions = args.partitions;
  options.sbatch_options = args.sbatch_options;
  std::string output = args.output;
  if (output.empty() && args.submit) output = "mocapforge-slurm-" + std::to_string(args.partitions) + ".sbatch";
  if (!output.empty()) options.script_path = Absolute(output);
  options.generated_by = CommandLine(args);
  if (Status s = options.Check(); !s.ok()) return ReportError(s);
  const std::string script = pipeline::SlurmScript(options);
  if (output.empty()) {
    std::fwrite(script.data(), 1, script.size(), stdout);
    return 0;
  }
  if (Status s = formats::WriteFileAtomic(options.script_path, script); !s.ok()) {
    ReportError(s);
    return 4;  // the output could not be written
  }
  ::chmod(options.script_path.c_str(), 0755);
  if (!args.submit) {
    std::fprintf(stderr, "slurm: wrote %s; submit the chain with: bash %s\n", options.script_path.c_str(),
                 pipeline::ShellWord(options.script_path).c_str());
    return 0;
  }
  return SubmitScript(options.script_path);
}

}  // namespace

void AddSlurmCommand(CLI::App& root, std::vector<Command>* commands) {
  auto args = std::make_shared<SlurmArgs>();
  CLI::App* app = root.add_subcommand(
      "slurm", "Write the partitioned build as a Slurm job chain: a job array of N 'build --partition I/N' "
               "tasks, merge-stats after it, then the array again for the shards (docs/scaling.md, \"Slurm\")");
  app->add_option("config", args->config, "Config TOML file")->required();
  app->add_option("--partitions", args->partitions, "N: the number of partitions (array tasks), >= 1")->required();
  app->add_option("--sbatch-option", args->sbatch_options,
                  "An sbatch option for every job, as an #SBATCH line; repeatable "
                  "(--sbatch-option=--time=04:00:00 --sbatch-option=--cpus-per-task=8; -j follows it)")
      ->allow_extra_args(false)
      ->type_name("OPT");
  app->add_option("-o,--output", args->output, "Write the script to FILE (default: print it)")->type_name("FILE");
  app->add_flag("--submit", args->submit,
                "Write the script (to -o FILE, default mocapforge-slurm-N.sbatch) and submit it with sbatch");
  app->add_option("--mocapforge", args->mocapforge, "The binary the jobs run (default: this one)")
      ->type_name("PATH");
  commands->push_back({app, [args] { return RunSlurm(*args); }});
}

}  // namespace mocapforge::cli
