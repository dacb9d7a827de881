// The bad-input corpus (tests/data/bad/, written by make_bad.py): every row of EXPECTED.tsv is
// one test that runs the real binary, `mocapforge inspect --json FILE`, under a memory and a
// CPU-time limit, and checks what the table says:
//  - rejected: the exit code (3), nothing on stdout, and exactly one line on stderr,
//    "mocapforge: error: FILE:LINE:COLUMN: message", starting with the table's fragment;
//  - accepted: exit 0 and the same motion as the clean file named in the table: equal
//    `inspect --json` (but for "path") and bit-identical `fk` positions and rotations.
// Rows under big/ (100 MB lines, 10,000- and 65,536-joint hierarchies) are written at test
// time into a temporary directory by make_bad.py --big, one file per test, then removed.
#include <gtest/gtest.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "formats/h5_file.h"
#include "tests/support/run_program.h"
#include "tests/support/temp_dir.h"

namespace mocapforge {
namespace {

namespace fs = std::filesystem;

// Limits for every run of the binary. CPU time rather than wall time, so a loaded machine does
// not fail the test; a wall-clock kill catches a process that blocks.
constexpr int kCpuSeconds = 20;
constexpr int kWallSeconds = 300;
constexpr long kMemoryKiB = 1024L * 1024;  // address space, 1 GiB (not under ASan)

const std::string kBadDir = std::string(MOCAPFORGE_TEST_DATA_DIR) + "/bad";

struct Row {
  std::string file;     // relative to tests/data/bad/, or big/NAME
  std::string outcome;  // "accepted" or "rejected"
  int exit_code = 0;
  std::string message;  // rejected: "line:column: message" prefix
  std::string same_as;  // accepted: the clean file, or "-"
};

// Test names and failure messages show the file, not the bytes of the struct.
void PrintTo(const Row& row, std::ostream* os) { *os << row.file; }

std::vector<Row> ReadTable() {
  std::vector<Row> rows;
  std::ifstream in(kBadDir + "/EXPECTED.tsv");
  std::string line;
  bool header = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::size_t start = 0;
    for (;;) {
      const std::size_t tab = line.find('\t', start);
      cells.push_back(
          line.substr(start, tab == std::string::npos ? std::string::npos : tab - start));
      if (tab == std::string::npos) break;
      start = tab + 1;
    }
    if (!header) {  // the column names
      header = true;
      continue;
    }
    if (cells.size() != 5) {
      rows.push_back({"malformed table row: " + line, "", -1, "", ""});
      continue;
    }
    rows.push_back({cells[0], cells[1], std::atoi(cells[2].c_str()), cells[3], cells[4]});
  }
  return rows;
}

using ScratchDir = ::mocapforge::testing::TempDir;  // tests/support/temp_dir.h

using testing::Quote;

struct RunResult {
  int exit_code = -1;  // -1: did not exit normally (killed by a limit)
  int signal = 0;
  std::string out;
  std::string err;
  double wall_s = 0.0;
};

// Runs `mocapforge args...` (testing::RunProgram, tests/support/run_program.h) in a shell
// that sets the limits first: `sh -c SCRIPT mocapforge args...`, the script exec-ing the
// binary ($0) with its arguments ($@).
RunResult RunMocapforge(const std::vector<std::string>& args) {
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "literal" + string.
  std::string script = "ulimit -t ";
  script += std::to_string(kCpuSeconds);
#ifndef MOCAPFORGE_SANITIZED  // AddressSanitizer reserves terabytes of address space
  script += "; ulimit -v ";
  script += std::to_string(kMemoryKiB);
#endif
  script += "; exec timeout -s KILL ";
  script += std::to_string(kWallSeconds);
  script += " \"$0\" \"$@\"";
  std::vector<std::string> sh_args = {"-c", script, MOCAPFORGE_BINARY};
  sh_args.insert(sh_args.end(), args.begin(), args.end());
  const auto start = std::chrono::steady_clock::now();
  const testing::RunResult run = testing::RunProgram("/bin/sh", sh_args);
  RunResult r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.exit_code = run.exit_code;
  // sh reports a child killed by signal N as exit code 128 + N.
  if (r.exit_code > 128) {
    r.signal = r.exit_code - 128;
    r.exit_code = -1;
  }
  r.out = run.out;
  r.err = run.err;
  return r;
}

std::string Describe(const std::string& file, const RunResult& r) {
  std::string s = "mocapforge inspect --json " + file + "\nexit " + std::to_string(r.exit_code);
  if (r.signal != 0) {
    s += " (killed by signal " + std::to_string(r.signal) + ": " + strsignal(r.signal) +
         "; limits: " + std::to_string(kCpuSeconds) + " s CPU, " +
         std::to_string(kMemoryKiB / 1024) + " MiB)";
  }
  return s + ", " + std::to_string(r.wall_s) + " s\nstderr: " + r.err.substr(0, 2000);
}

// What an accepted file gives: inspect --json without "path", and the fk arrays.
struct Motion {
  nlohmann::json summary;
  std::vector<float> positions, rotations;
  std::vector<std::uint64_t> position_dims, rotation_dims;
};

// Fills *m (with the fk arrays when `fk`); failures are fatal to the calling test.
void MotionOf(const ScratchDir& io, const std::string& path, bool fk_too, Motion* m) {
  const RunResult inspect = RunMocapforge({"inspect", "--json", path});
  ASSERT_EQ(inspect.exit_code, 0) << Describe(path, inspect);
  m->summary = nlohmann::json::parse(inspect.out, nullptr, false);
  ASSERT_FALSE(m->summary.is_discarded())
      << "inspect --json is not JSON: " << inspect.out.substr(0, 500);
  EXPECT_EQ(m->summary.value("format", ""), "mocapforge-inspect");
  m->summary.erase("path");
  if (!fk_too) return;

  const std::string h5 = io / "fk.h5";
  const RunResult fk = RunMocapforge({"fk", path, "-o", h5});
  ASSERT_EQ(fk.exit_code, 0) << "fk: " << Describe(path, fk);
  std::unique_ptr<formats::H5Reader> reader;
  ASSERT_TRUE(formats::H5Reader::Open(h5, &reader).ok());
  ASSERT_TRUE(reader->ReadFloat32("positions", &m->positions, &m->position_dims).ok());
  ASSERT_TRUE(reader->ReadFloat32("rotations", &m->rotations, &m->rotation_dims).ok());
  reader.reset();
  std::remove(h5.c_str());
}

bool SameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

class BadInput : public ::testing::TestWithParam<Row> {};

TEST_P(BadInput, BehavesAsTheTableSays) {
  const Row& row = GetParam();
  ASSERT_TRUE(row.outcome == "accepted" || row.outcome == "rejected") << row.file;
  ScratchDir io;
  ASSERT_TRUE(io.ok());

  std::string path = kBadDir + "/" + row.file;
  const std::string big = "big/";
  if (row.file.compare(0, big.size(), big) == 0) {
    const std::string name = row.file.substr(big.size());
    const std::string command = "/usr/bin/python3 " + Quote(kBadDir + "/make_bad.py") + " --big " +
                                Quote(io / "big") + " " + Quote(name);
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    path = io / row.file;
  }
  ASSERT_TRUE(fs::is_regular_file(path)) << path << " is missing: run tests/data/bad/make_bad.py";

  const RunResult r = RunMocapforge({"inspect", "--json", path});
  ASSERT_EQ(r.exit_code, row.exit_code) << Describe(path, r);
  if (row.outcome == "rejected") {
    EXPECT_TRUE(r.out.empty()) << r.out.substr(0, 500);
    const std::string expected = "mocapforge: error: " + path + ":" + row.message;
    EXPECT_EQ(r.err.compare(0, expected.size(), expected), 0)
        << "expected stderr to start with\n  " << expected << "\ngot\n  " << r.err.substr(0, 2000);
    ASSERT_FALSE(r.err.empty());
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1)
        << "the error is not one line: " << r.err.substr(0, 2000);
    return;
  }

  // Accepted: the same motion as the clean file. (Without one, e.g. the 10,000-joint chain,
  // inspect only; fk of that file is FkWritesTenThousandJoints below.)
  const bool compare = row.same_as != "-";
  Motion motion;
  MotionOf(io, path, compare, &motion);
  if (HasFatalFailure() || !compare) return;
  Motion clean;
  MotionOf(io, kBadDir + "/" + row.same_as, true, &clean);
  if (HasFatalFailure()) return;
  EXPECT_EQ(motion.summary, clean.summary) << "inspect --json differs from " << row.same_as;
  EXPECT_EQ(motion.position_dims, clean.position_dims);
  EXPECT_EQ(motion.rotation_dims, clean.rotation_dims);
  EXPECT_TRUE(SameBits(motion.positions, clean.positions))
      << "fk positions differ from " << row.same_as;
  EXPECT_TRUE(SameBits(motion.rotations, clean.rotations))
      << "fk rotations differ from " << row.same_as;
}

std::string RowName(const ::testing::TestParamInfo<Row>& info) {
  std::string name = info.param.file;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(Table, BadInput, ::testing::ValuesIn(ReadTable()), RowName);

// `fk` of the accepted 10,000-joint chain (big/deep_10000_joints.bvh): its joint names are one
// HDF5 attribute of 10,000 strings, over the 64 KiB an object header holds. formats/h5_file
// writes the 1.8 file format, which keeps such an attribute in dense storage (it used to exit
// 4, "cannot write attribute joints").
TEST(BadInputLimits, FkWritesTenThousandJoints) {
  ScratchDir io;
  ASSERT_TRUE(io.ok());
  const std::string command = "/usr/bin/python3 " + Quote(kBadDir + "/make_bad.py") + " --big " +
                              Quote(io / "big") + " deep_10000_joints.bvh";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const RunResult fk =
      RunMocapforge({"fk", io / "big/deep_10000_joints.bvh", "-o", io / "fk.h5"});
  ASSERT_EQ(fk.exit_code, 0) << fk.err;
  std::unique_ptr<formats::H5Reader> r;
  ASSERT_TRUE(formats::H5Reader::Open(io / "fk.h5", &r).ok());
  std::vector<std::string> joints;
  ASSERT_TRUE(r->GetAttribute("/", "joints", &joints).ok());
  ASSERT_EQ(joints.size(), 10000u);
  EXPECT_NE(joints.front(), joints.back());
  std::vector<std::uint64_t> dims;
  ASSERT_TRUE(r->Shape("/positions", &dims).ok());
  ASSERT_EQ(dims.size(), 3u);
  EXPECT_EQ(dims[1], 10000u);
  EXPECT_EQ(dims[2], 3u);
}

// The table itself: at least 40 committed files, every committed .bvh has a row, and the
// directory stays small.
TEST(BadInputTable, CoversEveryFileAndStaysSmall) {
  const std::vector<Row> rows = ReadTable();
  std::map<std::string, int> listed;
  int committed = 0;
  for (const Row& r : rows) {
    ++listed[r.file];
    if (r.file.compare(0, 4, "big/") != 0) ++committed;
  }
  EXPECT_GE(committed, 40);
  std::uintmax_t bytes = 0;
  for (const auto& entry : fs::directory_iterator(kBadDir)) {
    bytes += entry.file_size();
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() == ".bvh") {
      EXPECT_EQ(listed[name], 1) << name << " has no single row";
    }
  }
  for (const auto& [file, count] : listed) {
    EXPECT_EQ(count, 1) << file << " is listed " << count << " times";
  }
  EXPECT_LT(bytes, 1u << 20) << "tests/data/bad/ is " << bytes << " bytes";
}

}  // namespace
}  // namespace mocapforge
