// Issue #18 on a live single-node Slurm cluster (ctest runs this binary inside
// scripts/slurm_cluster.sh, which sets SLURM_CONF; without it the test fails saying so). The chain
// `mocapforge slurm --partitions 3 --submit` writes is submitted twice for a corpus of the CMU
// sample under six names (mirrored: 12 clips, two originals a partition), one capture too short
// and one unreadable: first with a binary that fails in map task 1, which must stop the chain
// with the script's message; then, resubmitted with `bash SCRIPT`, it must redo only partition 1's
// map and finish, and equal a single build: the same validation groups, statistics within
// 1e-12 relative, the same rows (clip, frame, variant, mirror) in the same split with the same
// values, and `mocapforge verify` passing on every part. Read with formats::H5Reader.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/h5_file.h"
#include "tests/support/run_program.h"
#include "tests/support/temp_dir.h"

namespace mocapforge {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ::mocapforge::testing::ReadAll;
using ::mocapforge::testing::RunProgram;
using ::mocapforge::testing::RunResult;
using ::mocapforge::testing::TempDir;
using ::mocapforge::testing::WriteAll;

RunResult Sh(const std::string& command) { return RunProgram("/bin/bash", {"-c", command}); }

// The job ids of "submitted: map A, merge B, shards C".
struct Chain {
  std::string map, merge, shards;
};
bool ParseChain(const std::string& out, Chain* chain) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex("submitted: map (\\d+), merge (\\d+), shards (\\d+)"))) return false;
  *chain = {m[1], m[2], m[3]};
  return true;
}

// Waits until squeue lists none of the chain's jobs; false after `seconds`.
bool WaitForChain(const Chain& c, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    const RunResult r = Sh("squeue -h -o %i --jobs=" + c.map + "," + c.merge + "," + c.shards);
    if (r.exit_code == 0 && r.out.empty()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  return false;
}

// "task:state" of every record of a job ("-:state" for a job that is no array), sorted.
std::string States(const std::string& job) {
  const RunResult r = Sh("scontrol show job -o " + job);
  std::vector<std::string> states;
  const std::regex task(R"( ArrayTaskId=(\S+))"), state(R"( JobState=(\S+))");
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    std::smatch t, s;
    if (!std::regex_search(line, s, state)) continue;
    states.push_back((std::regex_search(line, t, task) ? t[1].str() : "-") + ":" + s[1].str());
  }
  std::sort(states.begin(), states.end());
  std::string joined;
  for (const std::string& s : states) joined += (joined.empty() ? "" : " ") + s;
  return joined;
}

std::unique_ptr<formats::H5Reader> Open(const std::string& path) {
  std::unique_ptr<formats::H5Reader> reader;
  const Status s = formats::H5Reader::Open(path, &reader);
  EXPECT_TRUE(s.ok()) << s.message();
  return reader;
}

std::vector<double> Doubles(const formats::H5Reader& f, const std::string& name) {
  std::vector<double> v;
  std::vector<std::uint64_t> dims;
  EXPECT_TRUE(f.ReadFloat64(name, &v, &dims).ok()) << name;
  return v;
}

// Rows by (clip name, frame, terrain variant, mirrored): the split and the raw (denormalised)
// X then Y values.
using RowKey = std::tuple<std::string, std::uint32_t, std::uint16_t, std::uint8_t>;
struct Row {
  std::string split;
  std::vector<float> raw;
};

// Adds the rows of every shard of the dataset `dir` to *rows; counts keys seen twice in *repeats.
void AddRows(const std::string& dir, std::map<RowKey, Row>* rows, int* repeats) {
  const json manifest = json::parse(ReadAll(dir + "/manifest.json"));
  for (const json& shard : manifest["shards"]) {
    const auto f = Open(dir + "/" + shard["name"].get<std::string>());
    if (!f) return;
    std::string clips_text;
    ASSERT_TRUE(f->GetAttribute("/", "clips", &clips_text).ok());
    const json clips = json::parse(clips_text);
    std::vector<std::uint64_t> dims;
    std::vector<std::uint32_t> clip, frame;
    std::vector<std::uint16_t> terrain;
    std::vector<std::uint8_t> mirrored;
    ASSERT_TRUE(f->ReadUInt32("/clip", &clip, &dims).ok() && f->ReadUInt32("/frame", &frame, &dims).ok() &&
                f->ReadUInt16("/terrain", &terrain, &dims).ok() && f->ReadUInt8("/mirrored", &mirrored, &dims).ok());
    for (const char* side : {"X", "Y"}) {
      std::vector<float> values, mean, scale;
      ASSERT_TRUE(f->ReadFloat32(std::string("/") + side, &values, &dims).ok());
      ASSERT_TRUE(f->ReadFloat32(std::string("/norm/") + side + "_mean", &mean, &dims).ok());
      ASSERT_TRUE(f->ReadFloat32(std::string("/norm/") + side + "_std", &scale, &dims).ok());
      for (std::size_t r = 0; r < clip.size(); ++r) {
        Row& row = (*rows)[{clips[clip[r]]["name"].get<std::string>(), frame[r], terrain[r], mirrored[r]}];
        if (side[0] == 'X') {
          *repeats += row.split.empty() ? 0 : 1;
          row.split = shard["split"].get<std::string>();
        }
        for (std::size_t c = 0; c < mean.size(); ++c) {
          row.raw.push_back(values[r * mean.size() + c] * scale[c] + mean[c]);
        }
      }
    }
  }
}

// The chain's statistics against the single build's: counts equal, means within 1e-12 of the
// larger of their magnitude and the column's std, M2 within 1e-12 relative.
void ExpectSameStatistics(const std::string& single_path, const std::string& merged_path) {
  const auto single = Open(single_path), merged = Open(merged_path);
  ASSERT_TRUE(single && merged);
  std::vector<std::string> val_single, val_merged;
  ASSERT_TRUE(single->GetAttribute("/", "val_groups", &val_single).ok());
  ASSERT_TRUE(merged->GetAttribute("/", "val_groups", &val_merged).ok());
  EXPECT_EQ(val_merged, val_single);
  EXPECT_EQ(val_single.size(), 2u);  // round(0.34 x 6 groups with rows)
  for (const std::string side : {"/X", "/Y"}) {
    const std::vector<double> count = Doubles(*single, side + "/count");
    EXPECT_EQ(Doubles(*merged, side + "/count"), count) << side;
    const auto mean_s = Doubles(*single, side + "/mean"), mean_m = Doubles(*merged, side + "/mean");
    const auto m2_s = Doubles(*single, side + "/m2"), m2_m = Doubles(*merged, side + "/m2");
    ASSERT_TRUE(!count.empty() && mean_s.size() == mean_m.size() && m2_s.size() == m2_m.size() &&
                mean_s.size() == m2_s.size())
        << side;
    double worst_mean = 0.0, worst_m2 = 0.0;
    for (std::size_t c = 0; c < mean_s.size(); ++c) {
      const double spread = std::sqrt(m2_s[c] / count[0]);
      const double mean_scale = std::max({std::abs(mean_s[c]), std::abs(mean_m[c]), spread});
      const double m2_scale = std::max(std::abs(m2_s[c]), std::abs(m2_m[c]));
      if (mean_scale > 0) worst_mean = std::max(worst_mean, std::abs(mean_m[c] - mean_s[c]) / mean_scale);
      if (m2_scale > 0) worst_m2 = std::max(worst_m2, std::abs(m2_m[c] - m2_s[c]) / m2_scale);
    }
    EXPECT_LE(worst_mean, 1e-12) << side;
    EXPECT_LE(worst_m2, 1e-12) << side;
    std::printf("%s: %zu columns, largest relative difference chain vs single: mean %.2e, m2 %.2e\n", side.c_str(),
                mean_s.size(), worst_mean, worst_m2);
  }
}

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void ChainEqualsASingleBuild() {
  if (std::getenv("SLURM_CONF") == nullptr) {
    FAIL() << "SLURM_CONF is not set: this test runs inside a Slurm cluster that scripts/slurm_cluster.sh starts "
              "(ctest runs it as 'scripts/slurm_cluster.sh run slurm_chain_test'; it needs root and the Debian "
              "packages slurmctld slurmd slurm-client munge, which ./run.sh installs)";
  }
  const RunResult info = Sh("sinfo -h -o %t");
  ASSERT_EQ(info.exit_code, 0) << "the Slurm cluster does not answer: " << info.err;
  TempDir root;
  ASSERT_TRUE(root.ok());
  fs::create_directories(root / "captures");
  fs::create_directories(root / "logs");
  // Names chosen so that the stable hash gives each of the 3 partitions two originals.
  for (const char* name : {"walk0", "walk6", "walk9", "run1", "walk1", "walk3"}) {
    fs::copy_file(std::string(MOCAPFORGE_SAMPLES_DIR) + "/cmu/01_01_excerpt.bvh",
                  root / (std::string("captures/") + name + ".bvh"));
  }
  fs::copy_file(std::string(MOCAPFORGE_TEST_DATA_DIR) + "/bad/clean_cmu.bvh", root / "captures/short.bvh");
  WriteAll(root / "captures/broken.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n");
  // Separate work directories: the chain does all of its work itself.
  auto config = [](const std::string& name) {
    return "[input]\nfiles = [\"captures/*.bvh\"]\nprofile = \"auto\"\nmirror = true\n[output]\ndir = \"" + name +
           "\"\nwork = \"work-" + name + "\"\nshard_rows = 1500\nval_fraction = 0.34\nseed = 3\n";
  };
  WriteAll(root / "single.toml", config("single"));
  WriteAll(root / "parts.toml", config("parts"));
  const std::string bin = MOCAPFORGE_BINARY;
  auto start = std::chrono::steady_clock::now();
  RunResult r = RunProgram(bin, {"build", "-q", "-j", "1", root / "single.toml"});
  ASSERT_EQ(r.exit_code, 1) << r.err;  // the short and the broken capture skipped
  std::printf("single build, -j 1: %.1f s\n", Seconds(start));

  // The jobs run a wrapper that fails map task 1 while the file `fail` exists.
  const std::string wrapper = root / "mocapforge-wrapper";
  WriteAll(wrapper, "#!/bin/bash\nif [ -e " + root / "fail" + " ] && [ \"$1\" = build ] && [[ \" $* \" == *\" 1/3 \"* ]]; "
                    "then echo 'injected failure' >&2; exit 4; fi\nexec " + bin + " \"$@\"\n");
  ::chmod(wrapper.c_str(), 0755);
  WriteAll(root / "fail", "");
  start = std::chrono::steady_clock::now();
  const std::string script = root / "build.sbatch";
  r = RunProgram(bin, {"slurm", root / "parts.toml", "--partitions", "3", "--sbatch-option=--time=00:10:00",
                       "--sbatch-option=--cpus-per-task=1", "--sbatch-option=--mem=1G",
                       "--sbatch-option=--output=" + root / "logs/%x-%A_%a.log", "--mocapforge", wrapper, "-o", script,
                       "--submit"});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  Chain failed;
  ASSERT_TRUE(ParseChain(r.out, &failed)) << r.out;
  ASSERT_TRUE(WaitForChain(failed, 120)) << Sh("squeue").out;
  std::printf("chain with map task 1 failing, submit to stopped: %.1f s\n", Seconds(start));
  EXPECT_EQ(States(failed.map), "0:COMPLETED 1:FAILED 2:COMPLETED");
  EXPECT_EQ(States(failed.merge), "-:CANCELLED");
  EXPECT_EQ(States(failed.shards), "0-2:CANCELLED");  // never split into tasks
  const std::string log = ReadAll(root / ("logs/mocapforge-map-" + failed.map + "_1.log"));
  EXPECT_NE(log.find("injected failure\nmocapforge-slurm: map task 1 of 3: mocapforge build exited with 4. The jobs of "
                     "the chain after it are cancelled (afterok). Fix the cause, then submit again with 'bash " +
                     script + "': finished work is not redone\n"),
            std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(root / "parts/stats.h5"));  // no merge

  // Resubmitted as the message says: partitions 0 and 2 are up to date, partition 1 is built.
  const auto part0_time = fs::last_write_time(root / "parts/part-0-of-3/stats.h5");
  fs::remove(root / "fail");
  start = std::chrono::steady_clock::now();
  r = Sh("bash " + ::mocapforge::testing::Quote(script));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  Chain chain;
  ASSERT_TRUE(ParseChain(r.out, &chain)) << r.out;
  ASSERT_TRUE(WaitForChain(chain, 150)) << Sh("squeue").out;
  std::printf("resubmitted chain (3 map tasks, merge-stats, 3 shard tasks), submit to done: %.1f s\n", Seconds(start));
  EXPECT_EQ(States(chain.map), "0:COMPLETED 1:COMPLETED 2:COMPLETED");
  EXPECT_EQ(States(chain.merge), "-:COMPLETED");
  EXPECT_EQ(States(chain.shards), "0:COMPLETED 1:COMPLETED 2:COMPLETED");
  EXPECT_EQ(fs::last_write_time(root / "parts/part-0-of-3/stats.h5"), part0_time) << "partition 0 was redone";
  EXPECT_NE(ReadAll(root / ("logs/mocapforge-map-" + chain.map + "_0.log")).find("ingest: all 4 clips up to date"),
            std::string::npos);

  ExpectSameStatistics(root / "single/stats.h5", root / "parts/stats.h5");
  std::map<RowKey, Row> rows_single, rows_chain;
  int repeats = 0;
  AddRows(root / "single", &rows_single, &repeats);
  for (int i = 0; i < 3; ++i) {
    const std::string part = root / ("parts/part-" + std::to_string(i) + "-of-3");
    ASSERT_TRUE(fs::exists(part + "/manifest.json")) << part << " has no shards";
    r = RunProgram(bin, {"verify", part});
    EXPECT_EQ(r.exit_code, 0) << part << ": " << r.out << r.err;
    AddRows(part, &rows_chain, &repeats);
  }
  EXPECT_EQ(repeats, 0) << "rows that appear twice";
  ASSERT_EQ(rows_chain.size(), rows_single.size());
  std::size_t val_rows = 0, different = 0;
  for (const auto& [key, row] : rows_single) {
    const auto it = rows_chain.find(key);
    ASSERT_NE(it, rows_chain.end()) << std::get<0>(key) << " frame " << std::get<1>(key) << " is in no part";
    EXPECT_EQ(it->second.split, row.split) << std::get<0>(key);
    ASSERT_EQ(it->second.raw.size(), row.raw.size());
    for (std::size_t c = 0; c < row.raw.size(); ++c) {
      different += std::abs(it->second.raw[c] - row.raw[c]) > 1e-5f * (1.0f + std::abs(row.raw[c])) ? 1 : 0;
    }
    val_rows += row.split == "val" ? 1 : 0;
  }
  EXPECT_EQ(different, 0u) << "values that differ between the chain's parts and the single build";
  EXPECT_GT(val_rows, 0u);
  EXPECT_LT(val_rows, rows_single.size());
  std::printf("%zu rows (%zu val) in the single build and in the chain's 3 parts\n", rows_single.size(), val_rows);
}

TEST(SlurmChain, ThreePartitionsStopOnAFailedTaskThenEqualASingleBuild) { ChainEqualsASingleBuild(); }

}  // namespace
}  // namespace mocapforge
