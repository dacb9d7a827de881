// The partitioned build (docs/scaling.md, "Beyond one machine") as a Slurm job chain: the text of
// one bash script that submits a map job array, the merge-stats reduce and the shard job array,
// each after the one before it (afterok), and that is also the body of those jobs. Pure
// functions of the options (no file, no process); thread-safe.
#pragma once

#include <string>
#include <vector>

#include "formats/status.h"

namespace mocapforge::pipeline {

struct SlurmScriptOptions {
  // Paths as every node sees them (absolute: the jobs may start in another directory).
  std::string mocapforge = "mocapforge";  // the binary the jobs run
  std::string config;                     // the config file of every partition
  std::string output_dir;                 // the config's output.dir, resolved
  std::string script_path;                // where the script is written; "" when printed
  int partitions = 0;                     // N of --partition I/N, >= 1
  // Passed through as "#SBATCH <option>" lines, in order, so they apply to every job of the
  // chain: "--partition=gpu", "--time=04:00:00", "--mem=8G", "--cpus-per-task=8". The tasks'
  // -j follows SLURM_CPUS_PER_TASK (1 when not given).
  std::vector<std::string> sbatch_options;
  // The command line that generated the script, for its header comment ("" for none).
  std::string generated_by;

  // Every problem at once, as one kConfig status ("" fields, N < 1, an sbatch option that is
  // not one "-..." word on one line, or one the chain sets itself: --array, --dependency).
  Status Check() const;
};

// The job script. Run as `bash SCRIPT` (or `sbatch SCRIPT`) it submits the chain and prints
// the three job ids; run by Slurm with the argument map, merge or shards, it does that step.
// Options must pass Check().
std::string SlurmScript(const SlurmScriptOptions& options);

// `word` as one bash word: as it is when it holds only [A-Za-z0-9_./:=@%+,-], else in single
// quotes (each ' as '\'').
std::string ShellWord(const std::string& word);

}  // namespace mocapforge::pipeline
