// Progress and summary of `mocapforge build` on stderr (cli/stage_log.h): StageProgress against a
// fake clock (lines at Begin and End and at most one every 5 s when not a terminal; on a
// terminal one line redrawn at most 10 times a second; thread-safe counts), then the binary:
// plain progress lines in a log, a redrawn line on a pseudo terminal, none with --quiet, and
// the closing summary with the skipped clips and their reasons.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/stage_log.h"
#include "tests/support/temp_dir.h"

extern char** environ;

namespace mocapforge {
namespace {

namespace fs = std::filesystem;

using ScratchDir = ::mocapforge::testing::TempDir;  // tests/support/temp_dir.h

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// A StageProgress writing into memory, with a clock the test sets.
struct Fixture {
  explicit Fixture(bool terminal) {
    stream = ::open_memstream(&buffer, &size);
    cli::StageProgress::Options options;
    options.terminal = terminal;
    progress = std::make_unique<cli::StageProgress>(stream, options, [this] { return now; });
  }
  ~Fixture() {
    std::fclose(stream);
    std::free(buffer);
  }
  std::string Text() {
    std::fflush(stream);
    return std::string(buffer, size);
  }
  double now = 100.0;
  char* buffer = nullptr;
  std::size_t size = 0;
  std::FILE* stream = nullptr;
  std::unique_ptr<cli::StageProgress> progress;
};

TEST(StageProgress, PlainLinesAtBeginEndAndAtMostEveryFiveSeconds) {
  Fixture f(/*terminal=*/false);
  f.progress->Begin("features", 100, "clips");
  for (int k = 1; k <= 100; ++k) {  // one clip every 0.12 s: 12 s in all
    f.now += 0.12;
    f.progress->Advance(1);
  }
  f.progress->End();
  const std::vector<std::string> lines = Lines(f.Text());
  ASSERT_EQ(lines.size(), 4u) << f.Text();  // begin, at 5 s and 10 s, end
  EXPECT_EQ(lines[0], "features: 100 clips");
  EXPECT_EQ(lines[1].rfind("features: 42/100 clips, 8.3 clips/s, ETA 0:07", 0), 0u) << lines[1];
  EXPECT_EQ(lines[2].rfind("features: 84/100 clips", 0), 0u) << lines[2];
  EXPECT_EQ(lines[3], "features: 100/100 clips in 12.00 s");
  EXPECT_EQ(f.Text().find('\r'), std::string::npos);
  EXPECT_EQ(f.Text().find('\033'), std::string::npos);
}

TEST(StageProgress, TerminalLineIsRedrawnAtMostTenTimesASecond) {
  Fixture f(/*terminal=*/true);
  f.progress->Begin("ingest", 1000, "clips");
  for (int k = 1; k <= 1000; ++k) {  // 1000 clips in 2 s
    f.now += 0.002;
    f.progress->Advance(1);
  }
  f.progress->End();
  const std::string text = f.Text();
  const int draws = Count(text, "\r");
  EXPECT_GE(draws, 15) << text;
  EXPECT_LE(draws, 1 + 20 + 1) << text;  // Begin, <= 10 per second, End
  EXPECT_EQ(Count(text, "\033[K"), draws);
  EXPECT_EQ(Count(text, "\n"), 1);  // only the final line stays
  EXPECT_NE(text.find("ingest "), std::string::npos);
  EXPECT_NE(text.find("clips/s   ETA "), std::string::npos) << text;
  EXPECT_NE(text.find("\ringest: 1000/1000 clips in 2.00 s\033[K\n"), std::string::npos) << text;
}

TEST(StageProgress, AdvanceFromSeveralThreadsCountsEveryClip) {
  Fixture f(/*terminal=*/false);
  f.progress->Begin("label", 4000, "clips");
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int k = 0; k < 1000; ++k) f.progress->Advance(1);
    });
  }
  for (std::thread& t : threads) t.join();
  f.progress->End();
  EXPECT_NE(f.Text().find("label: 4000/4000 clips in "), std::string::npos) << f.Text();
}

TEST(StageProgress, DurationsForPeople) {
  EXPECT_EQ(cli::FormatDuration(0.4), "0:00");
  EXPECT_EQ(cli::FormatDuration(65), "1:05");
  EXPECT_EQ(cli::FormatDuration(3723), "1:02:03");
  EXPECT_EQ(cli::FormatDuration(-1), "--");
}

// ---- the binary -----------------------------------------------------------------------------

// samples/ copied into root, its demo config.
std::string DemoConfig(const ScratchDir& root) {
  fs::copy(MOCAPFORGE_SAMPLES_DIR, root / "samples", fs::copy_options::recursive);
  return root / "samples/demo.toml";
}

struct RunResult {
  int exit_code = -1;
  std::string err;
};

// Runs mocapforge with stderr into a file (not a terminal).
RunResult RunToFile(const ScratchDir& root, const std::vector<std::string>& args) {
  std::string command = std::string("'") + MOCAPFORGE_BINARY + "'";
  for (const std::string& a : args) command += " '" + a + "'";
  const std::string err = root / "stderr.txt";
  const int status = std::system((command + " >/dev/null 2>'" + err + "' </dev/null").c_str());
  RunResult r;
  if (status != -1 && WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  r.err = ReadAll(err);
  return r;
}

// Runs mocapforge with stderr on a pseudo terminal, and what it wrote there.
RunResult RunOnTerminal(const std::vector<std::string>& args) {
  RunResult r;
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) return r;
  const std::string slave_name = ::ptsname(master);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, slave_name.c_str(), O_RDWR | O_NOCTTY, 0);
  posix_spawn_file_actions_addclose(&actions, master);
  std::vector<std::string> argv_s = {MOCAPFORGE_BINARY};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, MOCAPFORGE_BINARY, &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    ::close(master);
    return r;
  }
  char chunk[4096];
  for (;;) {  // until the child closes the terminal (read fails with EIO)
    const ssize_t n = ::read(master, chunk, sizeof chunk);
    if (n > 0) {
      r.err.append(chunk, static_cast<std::size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;
    }
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(master);
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  return r;
}

TEST(BuildProgress, PlainLinesInALogRedrawnLineOnATerminalNothingWithQuiet) {
  ScratchDir root;
  const std::string config = DemoConfig(root);

  const RunResult logged = RunToFile(root, {"build", config, "--force"});
  ASSERT_EQ(logged.exit_code, 0) << logged.err;
  const std::string lines = "\n" + logged.err;
  for (const char* stage : {"ingest", "label", "terrain", "features", "shards"}) {
    EXPECT_NE(lines.find(std::string("\n") + stage + ": 2 clips\n"), std::string::npos) << stage << "\n" << logged.err;
    EXPECT_NE(lines.find(std::string("\n") + stage + ": 2/2 clips in "), std::string::npos) << stage << "\n" << logged.err;
  }
  EXPECT_EQ(logged.err.find('\r'), std::string::npos);

  const RunResult quiet = RunToFile(root, {"build", config, "--force", "--quiet"});
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.err.find("clips in "), std::string::npos) << quiet.err;
  EXPECT_EQ(quiet.err.find("ingest: 2 clips\n"), std::string::npos) << quiet.err;
  EXPECT_NE(quiet.err.find("build: time ingest "), std::string::npos) << quiet.err;  // the summary remains

  const RunResult tty = RunOnTerminal({"build", config, "--force"});
  ASSERT_EQ(tty.exit_code, 0) << tty.err;
  EXPECT_NE(tty.err.find("\033[K"), std::string::npos) << tty.err;
  EXPECT_NE(tty.err.find("\ringest"), std::string::npos) << tty.err;
  EXPECT_NE(tty.err.find("ingest: 2/2 clips in "), std::string::npos) << tty.err;
}

TEST(BuildProgress, ClosingSummaryListsSkippedClipsRowsBytesAndTimes) {
  ScratchDir root;
  const std::string corpus = MOCAPFORGE_CORPUS_DIR, samples = MOCAPFORGE_SAMPLES_DIR;
  const std::string toml = root / "corpus.toml";
  std::ofstream(toml) << "[input]\nfiles = [\"" << corpus << "/cmu/01_01.bvh\", \"" << samples
                      << "/cmu/01_01_excerpt.bvh\", \"" << corpus
                      << "/bandai/dataset-2_walk_normal_001.bvh\"]\nprofile = \"auto\"\nmirror = true\n"
                         "[output]\ndir = \"out\"\nwork = \"work\"\nshard_rows = 1000\nval_fraction = 0.1\n";
  const RunResult r = RunToFile(root, {"build", toml});
  ASSERT_EQ(r.exit_code, 1) << r.err;  // clips skipped
  EXPECT_NE(r.err.find("build: 4 clips ok, 2 skipped (reasons in " + root.path() + "/out/report.json)"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(Count(r.err, "\n  skipped "), 2) << r.err;
  EXPECT_NE(r.err.find("one dataset needs one skeleton"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" train rows (2 clips) + "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" val rows (2 clips) in "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" MB written -> " + root.path() + "/out\n"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("build: time ingest "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(", shards "), std::string::npos) << r.err;

  const RunResult again = RunToFile(root, {"build", toml, "--quiet"});
  EXPECT_EQ(again.exit_code, 1) << again.err;
  EXPECT_NE(again.err.find("; 0.0 MB written"), std::string::npos) << again.err;  // up to date
  EXPECT_EQ(Count(again.err, "\n  skipped "), 0) << again.err;  // --quiet: no skip lines
}

// DESIGN.md section 9's single-stage command for the shard stage: after a build it finds every
// stage up to date and leaves the dataset's bytes alone; after a change to the output settings
// it rewrites the shards the way build would.
TEST(BuildProgress, ShardCommandIsTheShardStage) {
  ScratchDir root;
  const std::string config = DemoConfig(root);
  const RunResult built = RunToFile(root, {"build", config, "--quiet"});
  ASSERT_EQ(built.exit_code, 0) << built.err;
  const std::string out = root / "out/demo";  // samples/demo.toml: dir = "../out/demo"
  const std::string manifest = ReadAll(out + "/manifest.json");
  ASSERT_FALSE(manifest.empty());

  const RunResult shard = RunToFile(root, {"shard", config});
  ASSERT_EQ(shard.exit_code, 0) << shard.err;
  EXPECT_NE(shard.err.find("; 0.0 MB written"), std::string::npos) << shard.err;
  EXPECT_EQ(ReadAll(out + "/manifest.json"), manifest);

  const RunResult forced = RunToFile(root, {"shard", config, "--force", "--quiet"});
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_EQ(ReadAll(out + "/manifest.json"), manifest);  // the same bytes, rewritten
  const RunResult verify = RunToFile(root, {"verify", out});
  EXPECT_EQ(verify.exit_code, 0) << verify.err;
}

}  // namespace
}  // namespace mocapforge
