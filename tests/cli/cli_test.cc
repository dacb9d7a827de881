// End-to-end tests of the mocapforge binary (DESIGN.md section 9): `inspect --json` on the
// corpus, `fk` output read back with the HDF5 C++ API directly and compared with the library's
// forward kinematics, exit codes and one-line messages for bad input and usage errors, --help
// on every subcommand, and no output or temporary file left by a failed run.
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/bvh.h"
#include "pipeline/raw_clip.h"
#include "tests/support/run_program.h"
#include "tests/support/temp_dir.h"

namespace mocapforge {
namespace {

namespace fs = std::filesystem;

// ---- helpers ----------------------------------------------------------------------------

using testing::ReadAll;
using testing::RunResult;

// A fresh temporary directory (tests/support/temp_dir.h) that lists its entries.
class ScratchDir : public testing::TempDir {
 public:
  // Names of the entries in the directory (or its subdirectory `sub`), sorted.
  std::vector<std::string> Entries(const std::string& sub = "") const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(sub.empty() ? path() : *this / sub)) {
      names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }
};

RunResult RunMocapforge(const std::vector<std::string>& args) {
  return testing::RunProgram(MOCAPFORGE_BINARY, args);
}

std::string Describe(const std::vector<std::string>& args, const RunResult& r) {
  std::string s = "mocapforge";
  for (const std::string& a : args) s += " " + a;
  return s + "\nexit " + std::to_string(r.exit_code) + "\nstderr: " + r.err;
}

std::size_t CountLines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

std::string Corpus(const std::string& relative) {
  return std::string(MOCAPFORGE_CORPUS_DIR) + "/" + relative;
}

// A small valid file: 2 joints, 3 frames.
const std::string kSmall =
    "HIERARCHY\n"
    "ROOT Hips\n{\n\tOFFSET 0 0 0\n"
    "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "\tJOINT Spine\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
    "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 5 0\n\t\t}\n\t}\n}\n"
    "MOTION\nFrames: 3\nFrame Time: 0.0333333\n"
    "0 90 0 0 0 0 90 0 0\n"
    "1 90 0 0 0 0 0 90 0\n"
    "2 90 0 0 0 0 0 0 90\n";

// ---- inspect ----------------------------------------------------------------------------

struct CorpusExpectation {
  const char* file;
  std::size_t frames;
  double fps;
  int joints;
  const char* units;
};

const CorpusExpectation kCorpus[] = {
    {"cmu/01_01.bvh", 2752, 120.0, 31, "cmu"},
    {"bandai/dataset-2_run_normal_001.bvh", 68, 30.0, 22, "centimetres"},
    {"bandai/dataset-2_walk-turn-left_normal_001.bvh", 102, 30.0, 22, "centimetres"},
    {"bandai/dataset-2_walk_normal_001.bvh", 273, 30.0, 22, "centimetres"},
    {"bandai/dataset-2_wave-both-hands_normal_001.bvh", 201, 30.0, 22, "centimetres"},
};

TEST(CliInspect, JsonOnEachCorpusFile) {
  for (const CorpusExpectation& e : kCorpus) {
    const std::vector<std::string> args = {"inspect", "--json", Corpus(e.file)};
    SCOPED_TRACE(e.file);
    const RunResult r = RunMocapforge(args);
    ASSERT_EQ(r.exit_code, 0) << Describe(args, r);
    EXPECT_EQ(r.err, "");
    const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, /*allow_exceptions=*/false);
    ASSERT_FALSE(j.is_discarded()) << r.out;
    EXPECT_EQ(j.at("format"), "mocapforge-inspect");
    EXPECT_EQ(j.at("path"), Corpus(e.file));
    EXPECT_EQ(j.at("frames").get<std::size_t>(), e.frames);
    EXPECT_NEAR(j.at("fps").get<double>(), e.fps, 0.01);  // 1 / 0.0083333 = 120.0005
    EXPECT_EQ(j.at("joints").get<int>(), e.joints);
    EXPECT_EQ(j.at("roots").get<int>(), 1);
    EXPECT_EQ(j.at("skeleton").size(), static_cast<std::size_t>(e.joints));
    EXPECT_EQ(j.at("units").at("guess"), e.units);
    EXPECT_TRUE(j.at("units").at("plausible").get<bool>());
    EXPECT_NEAR(j.at("duration_s").get<double>(),
                static_cast<double>(e.frames) * j.at("frame_time_s").get<double>(), 1e-9);
    // Channels per frame: the sum over the skeleton's joints.
    std::size_t channels = 0;
    for (const auto& joint : j.at("skeleton")) channels += joint.at("channels").size();
    EXPECT_EQ(j.at("channels").get<std::size_t>(), channels);
    EXPECT_EQ(j.at("skeleton")[0].at("parent").get<int>(), -1);
  }
}

TEST(CliInspect, CmuSkeletonDetails) {
  const RunResult r = RunMocapforge({"inspect", "--json", Corpus("cmu/01_01.bvh")});
  ASSERT_EQ(r.exit_code, 0);
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("channels").get<int>(), 6 + 30 * 3);
  EXPECT_EQ(j.at("joints_with_position_channels").get<int>(), 1);
  EXPECT_EQ(j.at("skeleton")[0].at("name"), "Hips");
  EXPECT_EQ(j.at("skeleton")[30].at("name"), "RThumb");
  EXPECT_EQ(j.at("standing_height").at("up_axis"), "y");
}

TEST(CliInspect, TextReport) {
  ScratchDir dir;
  const std::string path = dir.Write("small.bvh", kSmall);
  const RunResult r = RunMocapforge({"inspect", path});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("frames:          3\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Hips"), std::string::npos);
  EXPECT_NE(r.out.find("Spine"), std::string::npos);
}

// ---- fk ---------------------------------------------------------------------------------

struct H5Data {
  std::vector<hsize_t> dims;
  std::vector<float> values;
  std::size_t type_size = 0;
  H5T_class_t type_class = H5T_NO_CLASS;
};

H5Data ReadFloatDataset(const H5::H5File& file, const std::string& name) {
  H5Data d;
  H5::DataSet set = file.openDataSet(name);
  H5::DataSpace space = set.getSpace();
  d.dims.resize(static_cast<std::size_t>(space.getSimpleExtentNdims()));
  space.getSimpleExtentDims(d.dims.data());
  d.type_class = set.getTypeClass();
  d.type_size = set.getDataType().getSize();
  d.values.resize(static_cast<std::size_t>(space.getSimpleExtentNpoints()));
  set.read(d.values.data(), H5::PredType::NATIVE_FLOAT);
  return d;
}

std::vector<std::string> ReadStringListAttribute(const H5::H5File& file, const std::string& name) {
  H5::Attribute attr = file.openAttribute(name);
  H5::DataSpace space = attr.getSpace();
  const auto n = static_cast<std::size_t>(space.getSimpleExtentNpoints());
  // Variable-length UTF-8 strings in the file; the memory type must match the character set.
  EXPECT_TRUE(attr.getStrType().isVariableStr());
  EXPECT_EQ(attr.getStrType().getCset(), H5T_CSET_UTF8);
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  std::vector<char*> ptrs(n, nullptr);
  if (n > 0) attr.read(type, ptrs.data());
  std::vector<std::string> out;
  for (char* p : ptrs) out.emplace_back(p ? p : "");
  if (n > 0) H5Dvlen_reclaim(type.getId(), space.getId(), H5P_DEFAULT, ptrs.data());
  return out;
}

std::vector<int> ReadIntListAttribute(const H5::H5File& file, const std::string& name) {
  H5::Attribute attr = file.openAttribute(name);
  std::vector<int> out(static_cast<std::size_t>(attr.getSpace().getSimpleExtentNpoints()));
  if (!out.empty()) attr.read(H5::PredType::NATIVE_INT, out.data());
  return out;
}

double ReadDoubleAttribute(const H5::H5File& file, const std::string& name) {
  H5::Attribute attr = file.openAttribute(name);
  double v = 0;
  attr.read(H5::PredType::NATIVE_DOUBLE, &v);
  return v;
}

// Runs fk on `input` and compares the file with the library's forward kinematics.
void CheckFk(const std::string& input) {
  SCOPED_TRACE(input);
  ScratchDir dir;
  const std::string out = dir / "out.h5";
  const std::vector<std::string> args = {"fk", input, "-o", out};
  const RunResult r = RunMocapforge(args);
  ASSERT_EQ(r.exit_code, 0) << Describe(args, r);
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"out.h5"}));  // no temporary left

  formats::BvhReader reader;
  pipeline::RawClip clip;
  ASSERT_TRUE(pipeline::LoadRawClip(input, &reader, &clip).ok());
  const int frames = clip.global.frames;
  const int joints = clip.global.joints;

  H5::Exception::dontPrint();
  H5::H5File file(out, H5F_ACC_RDONLY);
  const H5Data positions = ReadFloatDataset(file, "/positions");
  const H5Data rotations = ReadFloatDataset(file, "/rotations");
  const std::vector<hsize_t> pos_dims = {static_cast<hsize_t>(frames),
                                         static_cast<hsize_t>(joints), 3};
  const std::vector<hsize_t> rot_dims = {static_cast<hsize_t>(frames),
                                         static_cast<hsize_t>(joints), 4};
  EXPECT_EQ(positions.dims, pos_dims);
  EXPECT_EQ(rotations.dims, rot_dims);
  EXPECT_EQ(positions.type_class, H5T_FLOAT);
  EXPECT_EQ(positions.type_size, 4u);
  EXPECT_EQ(rotations.type_size, 4u);
  ASSERT_EQ(positions.values.size(), static_cast<std::size_t>(frames) * joints * 3);
  ASSERT_EQ(rotations.values.size(), static_cast<std::size_t>(frames) * joints * 4);

  // A few frames and every joint, plus a stride through the whole clip.
  std::vector<int> sample_frames = {0, 1, frames / 2, frames - 1};
  for (int f = 0; f < frames; f += 97) sample_frames.push_back(f);
  for (int f : sample_frames) {
    for (int j = 0; j < joints; ++j) {
      const std::size_t i = clip.global.index(f, j);
      const Eigen::Vector3d& p = clip.global.position[i];
      const Eigen::Quaterniond& q = clip.global.rotation[i];
      for (int a = 0; a < 3; ++a) {
        ASSERT_NEAR(positions.values[3 * i + static_cast<std::size_t>(a)], p[a],
                    1e-6 * std::max(1.0, std::abs(p[a])))
            << "frame " << f << " joint " << j << " axis " << a;
      }
      const double wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
      for (int c = 0; c < 4; ++c) {
        ASSERT_NEAR(rotations.values[4 * i + static_cast<std::size_t>(c)], wxyz[c], 1e-6)
            << "frame " << f << " joint " << j << " component " << c;
      }
    }
  }
  EXPECT_EQ(ReadStringListAttribute(file, "joints"), clip.skeleton.names);
  EXPECT_EQ(ReadIntListAttribute(file, "parents"), clip.skeleton.parents);
  EXPECT_EQ(ReadDoubleAttribute(file, "fps"), clip.file.fps());
}

// HDF5 errors are exceptions; turn them into test failures that say what failed.
#define EXPECT_NO_H5_EXCEPTION(statement)                                               \
  try {                                                                                 \
    statement;                                                                          \
  } catch (const H5::Exception& e) {                                                    \
    ADD_FAILURE() << "HDF5: " << e.getFuncName() << ": " << e.getDetailMsg();           \
  }

TEST(CliFk, CmuFileMatchesTheLibrary) { EXPECT_NO_H5_EXCEPTION(CheckFk(Corpus("cmu/01_01.bvh"))); }

TEST(CliFk, BandaiFileMatchesTheLibrary) {
  EXPECT_NO_H5_EXCEPTION(CheckFk(Corpus("bandai/dataset-2_walk-turn-left_normal_001.bvh")));
}

void CheckSmallFk() {
  ScratchDir dir;
  const std::string input = dir.Write("small.bvh", kSmall);
  CheckFk(input);
  const std::string out = dir / "small.h5";
  ASSERT_EQ(RunMocapforge({"fk", input, "-o", out}).exit_code, 0);
  H5::H5File file(out, H5F_ACC_RDONLY);
  const H5Data p = ReadFloatDataset(file, "/positions");
  const H5Data q = ReadFloatDataset(file, "/rotations");
  // Frame 0: Hips at (0, 90, 0), unrotated; Spine 10 above it, its own Zrotation 90.
  EXPECT_EQ(std::vector<float>(p.values.begin(), p.values.begin() + 6),
            (std::vector<float>{0, 90, 0, 0, 100, 0}));
  // Spine's rotation in frame 0: Rz(90) = (w, x, y, z) = (cos 45, 0, 0, sin 45).
  EXPECT_NEAR(q.values[4], std::sqrt(0.5), 1e-7);
  EXPECT_NEAR(q.values[5], 0.0, 1e-7);
  EXPECT_NEAR(q.values[6], 0.0, 1e-7);
  EXPECT_NEAR(q.values[7], std::sqrt(0.5), 1e-7);
  EXPECT_EQ(ReadStringListAttribute(file, "joints"), (std::vector<std::string>{"Hips", "Spine"}));
  EXPECT_EQ(ReadIntListAttribute(file, "parents"), (std::vector<int>{-1, 0}));
  EXPECT_NEAR(ReadDoubleAttribute(file, "fps"), 30.0, 1e-4);
}

TEST(CliFk, SmallFileHasTheHandComputedPositions) { EXPECT_NO_H5_EXCEPTION(CheckSmallFk()); }

// ---- bad input and usage ----------------------------------------------------------------

TEST(CliErrors, MalformedFileIsExitThreeWithOneLocatedLine) {
  ScratchDir dir;
  const std::string bad = dir.Write("bad.bvh", "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 zero\n}\n");
  const std::string expected =
      "mocapforge: error: " + bad + ":4:13: expected a number as the z value of OFFSET, found "
      "'zero'\n";
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"inspect", bad}, {"inspect", "--json", bad},
        {"fk", bad, "-o", dir / "out.h5"}}) {
    const RunResult r = RunMocapforge(args);
    EXPECT_EQ(r.exit_code, 3) << Describe(args, r);
    EXPECT_EQ(r.err, expected);
    EXPECT_EQ(r.out, "");
  }
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"bad.bvh"}));
}

TEST(CliErrors, TruncatedMotionIsExitThreeWithOneLocatedLine) {
  ScratchDir dir;
  const std::string text = kSmall.substr(0, kSmall.size() - std::string("2 90 0 0 0 0 0 0 90\n").size());
  const std::string bad = dir.Write("short.bvh", text);
  const RunResult r = RunMocapforge({"inspect", bad});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err, "mocapforge: error: " + bad +
                       ":21:1: unexpected end of file: expected 3 frames (Frames: at line 17), "
                       "found 2\n");
}

TEST(CliErrors, MissingFileIsExitThreeWithOneLine) {
  ScratchDir dir;
  const std::string missing = dir / "missing.bvh";
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"inspect", missing}, {"fk", missing, "-o", dir / "out.h5"}}) {
    const RunResult r = RunMocapforge(args);
    EXPECT_EQ(r.exit_code, 3) << Describe(args, r);
    EXPECT_EQ(r.err, "mocapforge: error: " + missing + ": cannot open: No such file or directory\n");
    EXPECT_EQ(CountLines(r.err), 1u);
  }
  EXPECT_TRUE(dir.Entries().empty());
}

TEST(CliErrors, DirectoryAsInputIsExitThree) {
  ScratchDir dir;
  const RunResult r = RunMocapforge({"inspect", dir.path()});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err, "mocapforge: error: " + dir.path() + ": is a directory, expected a file\n");
}

TEST(CliErrors, UsageErrorsAreExitTwo) {
  ScratchDir dir;
  const std::string good = dir.Write("good.bvh", kSmall);
  const std::vector<std::vector<std::string>> cases = {
      {},
      {"frobnicate"},
      {"inspect"},
      {"inspect", good, "extra"},
      {"inspect", "--bogus", good},
      {"fk", good},
      {"fk", "-o", dir / "out.h5"},
      {"fk", good, "-o"},
      {"--bogus"},
      {"build", dir / "none.toml", "-j", "40000"},  // above pipeline::kMaxThreads (256)
      {"build", dir / "none.toml", "-j", "100000"},
      {"label", dir / "none.toml", "-j", "-1"},
  };
  for (const auto& args : cases) {
    const RunResult r = RunMocapforge(args);
    EXPECT_EQ(r.exit_code, 2) << Describe(args, r);
    EXPECT_NE(r.err, "") << Describe(args, r);
  }
  EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"good.bvh"}));
  const RunResult big = RunMocapforge({"build", dir / "none.toml", "-j", "40000"});
  EXPECT_NE(big.err.find("--threads: Value 40000 not in range 0 to 256"), std::string::npos) << big.err;
}

// The subcommands listed by the top-level --help (so commands added later are covered too).
std::vector<std::string> Subcommands() {
  const RunResult r = RunMocapforge({"--help"});
  std::vector<std::string> names;
  std::istringstream lines(r.out);
  std::string line;
  bool in_list = false;
  while (std::getline(lines, line)) {
    if (line.rfind("Subcommands:", 0) == 0 || line.rfind("SUBCOMMANDS:", 0) == 0) {
      in_list = true;
      continue;
    }
    if (!in_list) continue;
    if (line.empty() || line[0] != ' ') {
      if (!names.empty()) break;
      continue;
    }
    std::istringstream words(line);
    std::string name;
    words >> name;
    if (!name.empty()) names.push_back(name);
  }
  return names;
}

TEST(CliHelp, HelpExitsZeroForEverySubcommand) {
  const RunResult top = RunMocapforge({"--help"});
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("mocapforge"), std::string::npos);
  const std::vector<std::string> names = Subcommands();
  EXPECT_NE(std::find(names.begin(), names.end(), "inspect"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "fk"), names.end());
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    for (const char* flag : {"--help", "-h"}) {
      const RunResult r = RunMocapforge({name, flag});
      EXPECT_EQ(r.exit_code, 0) << Describe({name, flag}, r);
      EXPECT_NE(r.out.find(name), std::string::npos) << r.out;
      EXPECT_EQ(r.err, "");
    }
  }
  // Every command of DESIGN.md section 9.
  for (const char* command : {"inspect", "fk", "build", "ingest", "label", "terrain", "features",
                              "shard", "contacts", "stats", "merge-stats", "verify", "render"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), command), names.end()) << command;
  }
  const RunResult version = RunMocapforge({"--version"});
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.out.rfind("mocapforge ", 0), 0u) << version.out;
}

// ---- failed runs leave nothing behind ---------------------------------------------------

TEST(CliFk, FailedRunsLeaveNoOutputAndNoTemporaryFile) {
  ScratchDir dir;
  const std::string good = dir.Write("good.bvh", kSmall);
  const std::string bad = dir.Write("bad.bvh", kSmall + "garbage\n");
  {
    // Bad input: exit 3, nothing written.
    const RunResult r = RunMocapforge({"fk", bad, "-o", dir / "out.h5"});
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_EQ(CountLines(r.err), 1u) << r.err;
    EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"bad.bvh", "good.bvh"}));
  }
  {
    // An output directory that does not exist: an output failure (exit 4), one line.
    const RunResult r = RunMocapforge({"fk", good, "-o", dir / "missing/out.h5"});
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_EQ(CountLines(r.err), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("mocapforge: error: " + (dir / "missing/out.h5") + ": ", 0), 0u)
        << r.err;
    EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"bad.bvh", "good.bvh"}));
  }
  {
    // The output path is a directory: the HDF5 file is written under its temporary name, the
    // rename fails, and the temporary must be removed.
    fs::create_directory(dir / "taken");
    const RunResult r = RunMocapforge({"fk", good, "-o", dir / "taken"});
    EXPECT_EQ(r.exit_code, 4) << r.err;
    EXPECT_EQ(CountLines(r.err), 1u) << r.err;
    EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"bad.bvh", "good.bvh", "taken"}));
    EXPECT_TRUE(dir.Entries("taken").empty());
  }
  {
    // A failed run does not touch an existing output.
    const std::string out = dir / "keep.h5";
    ASSERT_EQ(RunMocapforge({"fk", good, "-o", out}).exit_code, 0);
    const std::string before = ReadAll(out);
    ASSERT_FALSE(before.empty());
    EXPECT_EQ(RunMocapforge({"fk", bad, "-o", out}).exit_code, 3);
    EXPECT_EQ(ReadAll(out), before);
    EXPECT_EQ(dir.Entries(), (std::vector<std::string>{"bad.bvh", "good.bvh", "keep.h5", "taken"}));
  }
}

}  // namespace
}  // namespace mocapforge
