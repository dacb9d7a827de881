// Tests of `mocapforge verify` (inspect/verify.h): it passes on a fresh build and names the file
// and the defect for each kind of damage, one defect per test: a flipped byte, a truncated,
// missing or unlisted shard, a missing manifest, a NaN in X, /norm that differs from stats.h5, a
// clip index out of range (the last three written with the HDF5 C++ API into a copy of the
// shard, the manifest's checksum recomputed so that only the intended check fires). And a build
// killed with SIGKILL at random (seeded) moments, ten times, never leaves a directory that looks
// complete but fails verify; each rerun gives the bytes of an uninterrupted build.
#include <gtest/gtest.h>

#include <H5Cpp.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/config.h"
#include "formats/sha256.h"
#include "pipeline/stages.h"
#include "inspect/verify.h"
#include "tests/support/run_program.h"
#include "tests/support/temp_dir.h"

extern char** environ;

namespace mocapforge {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- helpers ----------------------------------------------------------------------------

using ScratchDir = ::mocapforge::testing::TempDir;  // tests/support/temp_dir.h

using ::mocapforge::testing::Quote;  // tests/support/run_program.h
using ::mocapforge::testing::ReadAll;
using ::mocapforge::testing::WriteAll;

using ::mocapforge::testing::RunResult;

// Runs the binary with `args`, capturing stdout and stderr in files of a private directory.
RunResult RunMocapforge(const std::vector<std::string>& args) {
  return ::mocapforge::testing::RunProgram(MOCAPFORGE_BINARY, args);
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string Problems(const inspect::VerifyResult& r) {
  std::string s;
  for (const inspect::VerifyProblem& p : r.problems) s += inspect::FormatProblem(p) + "\n";
  return s;
}

// Several clips (two originals and their mirrors), small shards, output in root/out.
formats::Config CorpusConfig(const std::string& root) {
  const std::string text = "[input]\nfiles = [\"" + std::string(MOCAPFORGE_CORPUS_DIR) + "/cmu/01_01.bvh\", \"" +
                           std::string(MOCAPFORGE_SAMPLES_DIR) +
                           "/cmu/01_01_excerpt.bvh\"]\nprofile = \"auto\"\nmirror = true\n"
                           "[output]\ndir = \"out\"\nwork = \"work\"\nshard_rows = 1000\n";
  formats::Config config;
  const Status s = formats::LoadConfig(text, "corpus.toml", &config, root);
  EXPECT_TRUE(s.ok()) << s.message();
  return config;
}

// Recomputes the manifest's sha256 and size of shard `name` after a deliberate edit, so that
// only the check aimed at passes or fails.
void RecomputeManifestEntry(const std::string& dir, const std::string& name) {
  json m = json::parse(ReadAll(dir + "/manifest.json"));
  for (json& s : m["shards"]) {
    if (s["name"] != name) continue;
    std::string sha;
    ASSERT_TRUE(formats::Sha256File(dir + "/" + name, &sha).ok());
    s["sha256"] = sha;
    s["bytes"] = fs::file_size(dir + "/" + name);
  }
  m["totals"]["bytes"] = 0;  // not checked
  WriteAll(dir + "/manifest.json", m.dump(2) + "\n");
}

// Writes one value into dataset `name` of an HDF5 file (1-D or 2-D), in place.
template <typename T>
void WriteValue(const std::string& path, const std::string& name, std::vector<hsize_t> at, T value,
                const H5::PredType& type) {
  H5::H5File f(path, H5F_ACC_RDWR);
  H5::DataSet set = f.openDataSet(name);
  H5::DataSpace file_space = set.getSpace();
  std::vector<hsize_t> count(at.size(), 1);
  file_space.selectHyperslab(H5S_SELECT_SET, count.data(), at.data());
  const hsize_t one = 1;
  H5::DataSpace memory_space(1, &one);
  set.write(&value, type, memory_space, file_space);
  f.close();
}

// ---- the demo dataset, damaged one way per test ---------------------------------------------

class VerifyDemo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    H5::Exception::dontPrint();
    built_ = new ScratchDir;
    fs::copy(MOCAPFORGE_SAMPLES_DIR, *built_ / "samples", fs::copy_options::recursive);
    formats::Config config;
    ASSERT_TRUE(formats::LoadConfigFile(*built_ / "samples/demo.toml", &config).ok());
    pipeline::RunOptions options;
    options.quiet = true;
    pipeline::PipelineResult result;
    const Status s = pipeline::RunPipeline(config, options, pipeline::Stage::kShards, {}, &result);
    ASSERT_TRUE(s.ok()) << s.message();
    out_ = config.output.dir;
  }
  static void TearDownTestSuite() { delete built_; }

  // A private copy of the built dataset for one test to damage.
  void SetUp() override {
    ASSERT_FALSE(out_.empty());
    dir_ = scratch_ / "dataset";
    fs::copy(out_, dir_, fs::copy_options::recursive);
    shard_ = dir_ + "/train-00000.h5";
    ASSERT_TRUE(fs::exists(shard_));
  }

  // Runs `mocapforge verify` and expects exit 3 with a problem line that starts with `file` and
  // contains `what`; every stderr line names a file of the dataset.
  void ExpectProblem(const std::string& file, const std::string& what) {
    const RunResult r = RunMocapforge({"verify", dir_});
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_EQ(r.out, "");
    bool found = false;
    for (const std::string& line : Lines(r.err)) {
      EXPECT_EQ(line.rfind(dir_, 0), 0u) << "a problem line that names no file of the dataset: " << line;
      if (line.rfind(file + ": ", 0) == 0 && line.find(what) != std::string::npos) found = true;
    }
    EXPECT_TRUE(found) << "expected a line '" << file << ": ..." << what << "...' in:\n" << r.err;
  }

  // The library's verdict has exactly one problem, about `file`, mentioning every `what`.
  void ExpectOnlyProblem(const std::string& file, const std::vector<std::string>& whats) {
    const inspect::VerifyResult r = inspect::VerifyDataset(dir_);
    ASSERT_EQ(r.problems.size(), 1u) << Problems(r);
    EXPECT_EQ(r.problems[0].file, file);
    for (const std::string& w : whats) EXPECT_NE(r.problems[0].what.find(w), std::string::npos) << Problems(r);
    ExpectProblem(file, whats.front());
  }

  static ScratchDir* built_;
  inline static std::string out_;
  ScratchDir scratch_;
  std::string dir_, shard_;
};
ScratchDir* VerifyDemo::built_ = nullptr;

TEST_F(VerifyDemo, PassesOnAFreshBuild) {
  const inspect::VerifyResult result = inspect::VerifyDataset(dir_);
  EXPECT_TRUE(result.ok()) << Problems(result);
  const json m = json::parse(ReadAll(dir_ + "/manifest.json"));
  EXPECT_EQ(result.shards, static_cast<int>(m["shards"].size()));
  const RunResult r = RunMocapforge({"verify", dir_});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, "verify: " + std::to_string(m["shards"].size()) + " shards, " +
                       std::to_string(m["totals"]["train_rows"].get<long>() + m["totals"]["val_rows"].get<long>()) +
                       " rows, all checks passed\n");
}

TEST_F(VerifyDemo, FlippedByteInAShardIsASha256Mismatch) {
  std::string bytes = ReadAll(shard_);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x5a);
  WriteAll(shard_, bytes);
  ExpectProblem(shard_, "sha256");
}

TEST_F(VerifyDemo, TruncatedShard) {
  fs::resize_file(shard_, fs::file_size(shard_) / 2);
  ExpectProblem(shard_, "bytes, the manifest says");
}

TEST_F(VerifyDemo, MissingShard) {
  fs::remove(shard_);
  ExpectProblem(shard_, "missing");
}

TEST_F(VerifyDemo, UnlistedShard) {
  fs::copy_file(shard_, dir_ + "/train-00001.h5");
  ExpectOnlyProblem(dir_ + "/train-00001.h5", {"not listed in the manifest"});
}

TEST_F(VerifyDemo, MissingManifestMeansIncomplete) {
  fs::remove(dir_ + "/manifest.json");
  ExpectOnlyProblem(dir_ + "/manifest.json", {"missing", "incomplete"});
}

TEST_F(VerifyDemo, ModifiedStats) {
  std::string bytes = ReadAll(dir_ + "/stats.h5");
  bytes[bytes.size() - 8] = static_cast<char>(bytes[bytes.size() - 8] ^ 0x01);
  WriteAll(dir_ + "/stats.h5", bytes);
  ExpectProblem(dir_ + "/stats.h5", "sha256");
}

TEST_F(VerifyDemo, NanInX) {
  WriteValue(shard_, "/X", {3, 10}, std::numeric_limits<float>::quiet_NaN(), H5::PredType::NATIVE_FLOAT);
  RecomputeManifestEntry(dir_, "train-00000.h5");
  ExpectOnlyProblem(shard_, {"NaN or Inf", "/X", "row 3, column 10 (block fine_past)"});
}

TEST_F(VerifyDemo, InfInY) {
  WriteValue(shard_, "/Y", {5, 0}, std::numeric_limits<float>::infinity(), H5::PredType::NATIVE_FLOAT);
  RecomputeManifestEntry(dir_, "train-00000.h5");
  ExpectOnlyProblem(shard_, {"NaN or Inf", "/Y", "row 5, column 0 (block root_velocity)"});
}

TEST_F(VerifyDemo, NormThatDiffersFromStats) {
  WriteValue(shard_, "/norm/X_std", {7}, 0.125f, H5::PredType::NATIVE_FLOAT);
  RecomputeManifestEntry(dir_, "train-00000.h5");
  ExpectOnlyProblem(shard_, {"/norm/X_std differs from stats.h5 /X/std", "first column 7"});
}

TEST_F(VerifyDemo, ClipIndexOutOfRange) {
  WriteValue(shard_, "/clip", {0}, std::uint32_t{99}, H5::PredType::NATIVE_UINT32);
  RecomputeManifestEntry(dir_, "train-00000.h5");
  ExpectOnlyProblem(shard_, {"/clip", "outside the clips table", "row 0"});
}

TEST_F(VerifyDemo, RowCountDiffersFromManifest) {
  json m = json::parse(ReadAll(dir_ + "/manifest.json"));
  m["shards"][0]["rows"] = m["shards"][0]["rows"].get<int>() + 1;
  m["totals"]["train_rows"] = m["shards"][0]["rows"];
  WriteAll(dir_ + "/manifest.json", m.dump(2));
  ExpectOnlyProblem(shard_, {"rows, the manifest says"});
}

// ---- a build killed at a random moment ---------------------------------------------------------

// Starts `mocapforge build config -j 2 --quiet [extra]` with its output discarded.
pid_t StartBuild(const std::string& config, const std::vector<std::string>& extra = {}) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  std::vector<std::string> args = {MOCAPFORGE_BINARY, "build", config, "-j", "2", "--quiet"};
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, MOCAPFORGE_BINARY, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

std::vector<std::string> TemporaryFiles(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) names.push_back(e.path().string());
  }
  return names;
}

// Every file of `dir` (not recursive) with its bytes.
std::map<std::string, std::string> FilesOf(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file()) files[e.path().filename().string()] = ReadAll(e.path().string());
  }
  return files;
}

// DESIGN.md sections 7 and 11: SIGKILL at a random moment leaves either no manifest or a dataset
// that verifies; the rerun completes it, and its shards, stats.h5 and manifest equal an
// uninterrupted build's byte for byte, with no temporary file left anywhere. Ten trials at
// moments drawn from a fixed seed (MOCAPFORGE_KILL_SEED replays another): even trials kill a
// build from nothing, odd ones a `--force` rebuild over the complete dataset of the trial before
// (the moment where a complete dataset could be left half-replaced).
TEST(VerifyKill, KilledBuildNeverLooksCompleteAndItsRerunMatchesAnUninterruptedBuild) {
  ScratchDir root;
  const formats::Config config = CorpusConfig(root.path());
  const std::string toml = root / "corpus.toml";
  WriteAll(toml, formats::ToToml(config));
  const std::string out = config.output.dir, work = config.output.work;

  // The uninterrupted build, and how long it takes.
  const auto t0 = std::chrono::steady_clock::now();
  const RunResult reference = RunMocapforge({"build", toml, "-j", "2", "--quiet"});
  const double build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(reference.exit_code, 0) << reference.err;
  ASSERT_TRUE(inspect::VerifyDataset(out).ok()) << Problems(inspect::VerifyDataset(out));
  const std::string reference_manifest = ReadAll(out + "/manifest.json");
  ASSERT_GE(json::parse(reference_manifest)["shards"].size(), 3u);
  std::map<std::string, std::string> reference_files = FilesOf(out);
  reference_files.erase("report.json");  // holds the stages' timings
  ASSERT_TRUE(reference_files.count("stats.h5"));

  std::uint64_t seed = 20261213;
  if (const char* s = std::getenv("MOCAPFORGE_KILL_SEED")) seed = std::strtoull(s, nullptr, 10);
  std::printf("kill seed %llu (MOCAPFORGE_KILL_SEED), uninterrupted build %.0f ms\n",
              static_cast<unsigned long long>(seed), build_ms);
  std::mt19937_64 random(seed);
  // From nothing: over the whole build (ingest .. manifest), short of its end so that most
  // trials kill it. Over a complete dataset: its second half, where the shard stage replaces it.
  std::uniform_real_distribution<double> delay_ms(20.0, std::max(100.0, 0.95 * build_ms));
  std::uniform_real_distribution<double> late_delay_ms(0.5 * build_ms, std::max(100.0, build_ms));
  int killed = 0, with_manifest = 0;
  for (int trial = 0; trial < 10; ++trial) {
    const bool over_complete = trial % 2 == 1;
    double delay = over_complete ? late_delay_ms(random) : delay_ms(random);
    SCOPED_TRACE("trial " + std::to_string(trial) + (over_complete ? " (--force over a complete dataset)" : "") +
                 ": killed after " + std::to_string(delay) + " ms or less (seed " + std::to_string(seed) + ")");
    // A build that finished before its kill (the machine got faster than during the reference
    // build) is run again with half the delay, up to three times, so that the trial kills.
    bool finished = true;
    for (int attempt = 0; attempt < 4 && finished; ++attempt, delay *= 0.5) {
      if (!over_complete) {
        fs::remove_all(out);
        fs::remove_all(work);
      }
      const pid_t pid = over_complete ? StartBuild(toml, {"--force"}) : StartBuild(toml);
      ASSERT_GT(pid, 0);
      std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(delay));
      ::kill(pid, SIGKILL);
      int status = 0;
      ASSERT_EQ(::waitpid(pid, &status, 0), pid);
      finished = WIFEXITED(status);
    }
    if (!finished) delay *= 2.0;  // the delay of the attempt that killed, for the log line
    killed += finished ? 0 : 1;
    const bool manifest = fs::exists(out + "/manifest.json");
    with_manifest += manifest ? 1 : 0;
    std::printf("trial %d: %s after %.0f ms, %s\n", trial, finished ? "finished" : "killed", delay,
                manifest ? "manifest present" : "no manifest");
    if (manifest) {
      const inspect::VerifyResult r = inspect::VerifyDataset(out);
      EXPECT_TRUE(r.ok()) << "a manifest exists but verify fails:\n" << Problems(r);
    }
    const RunResult rerun = RunMocapforge({"build", toml, "-j", "2", "--quiet"});
    ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
    const inspect::VerifyResult r = inspect::VerifyDataset(out);
    EXPECT_TRUE(r.ok()) << Problems(r);
    EXPECT_EQ(ReadAll(out + "/manifest.json"), reference_manifest);
    std::map<std::string, std::string> files = FilesOf(out);
    files.erase("report.json");
    EXPECT_EQ(files.size(), reference_files.size());
    for (const auto& [name, bytes] : reference_files) {
      EXPECT_TRUE(files.count(name) && files[name] == bytes) << name << " differs from the uninterrupted build's";
    }
    EXPECT_EQ(TemporaryFiles(root.path()), std::vector<std::string>{}) << "temporary files of the killed run left behind";
  }
  std::printf("%d of 10 builds killed, %d left a manifest\n", killed, with_manifest);
  EXPECT_GE(killed, 3);  // most moments fell inside the builds
}

}  // namespace
}  // namespace mocapforge
