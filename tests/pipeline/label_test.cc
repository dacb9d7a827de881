// The label stage (pipeline/label.h) end to end on a temporary copy of tests/data/corpus, as the
// label issue's done-when: walking clips mostly walk, the running clip mostly jog, the waving
// clip mostly stand, realistic duty factors, mirrored clips with their feet swapped, the
// labels fields of report.json; the cache (a second run does nothing; `contacts --velocity V`
// rewrites the labels but not the clips, and a second identical call does nothing); and
// `label --eval` against synthetic annotation files written beside a copy of a corpus file.
// Figures and the thresholds behind them: docs/labels.md.
#include "pipeline/label.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/config.h"
#include "formats/file_io.h"
#include "pipeline/clip_files.h"
#include "pipeline/inputs.h"
#include "pipeline/stages.h"
#include "tests/support/temp_dir.h"

namespace mocapforge::pipeline {
namespace {
namespace fs = std::filesystem;
using Strings = std::vector<std::string>;

const std::string kCorpus = fs::path(MOCAPFORGE_CORPUS_DIR).lexically_normal().string();
const Strings kCorpusFiles = {kCorpus + "/cmu/01_01.bvh",
                              kCorpus + "/bandai/dataset-2_run_normal_001.bvh",
                              kCorpus + "/bandai/dataset-2_walk-turn-left_normal_001.bvh",
                              kCorpus + "/bandai/dataset-2_walk_normal_001.bvh",
                              kCorpus + "/bandai/dataset-2_wave-both-hands_normal_001.bvh"};
const std::string kCmu = "01_01";
const std::string kRun = "dataset-2_run_normal_001";
const std::string kTurn = "dataset-2_walk-turn-left_normal_001";
const std::string kWalk = "dataset-2_walk_normal_001";
const std::string kWave = "dataset-2_wave-both-hands_normal_001";
constexpr int kStand = 0, kWalkClass = 1, kJog = 2;

using TempDir = ::mocapforge::testing::TempDir;  // tests/support/temp_dir.h

std::string ReadText(const std::string& path) {
  std::string text;
  EXPECT_TRUE(formats::ReadFileInto(path, &text).ok()) << path;
  return text;
}

// Copies `files` into `dir` (flat, writable, so annotation files can go beside them) and
// writes `dir`/config.toml over them (`*.bvh`, work directory `dir`/work). Clip ids are then
// the file names.
std::string SetUpCopy(const TempDir& dir, const Strings& files, bool mirror) {
  for (const std::string& f : files) {
    const fs::path to = fs::path(dir.path()) / fs::path(f).filename();
    fs::copy_file(f, to, fs::copy_options::overwrite_existing);
    fs::permissions(to, fs::perms::owner_read | fs::perms::owner_write);
  }
  const std::string path = dir / "config.toml";
  std::ofstream(path) << "[input]\nfiles = [\"*.bvh\"]\nmirror = " << (mirror ? "true" : "false")
                      << "\n[output]\nwork = \"work\"\ndir = \"out\"\n";
  return path;
}

formats::Config Load(const std::string& path) {
  formats::Config config;
  const Status s = formats::LoadConfigFile(path, &config);
  EXPECT_TRUE(s.ok()) << s.message();
  return config;
}

PipelineResult Label(const formats::Config& config, const ContactOverrides& overrides = {}) {
  RunOptions options;
  options.quiet = true;
  options.threads = 2;
  PipelineResult result;
  const Status s = RunPipeline(config, options, Stage::kLabel, overrides, &result);
  EXPECT_TRUE(s.ok()) << s.message();
  return result;
}

std::map<std::string, LabelledClip> ById(const LabelResult& r) {
  std::map<std::string, LabelledClip> out;
  for (const LabelledClip& c : r.clips) out[c.id] = c;
  return out;
}

// Share of frames in which a foot (heel or toe) is in contact, left and right.
std::array<double, 2> FootDuty(const std::string& work, const std::string& id) {
  ClipLabels labels;
  const Status s = ReadLabels(LabelsPath(work, id), &labels);
  EXPECT_TRUE(s.ok()) << s.message();
  std::array<double, 2> duty{};
  for (int f = 0; f < labels.frames; ++f) {
    const float* c = labels.contacts.data() + static_cast<std::size_t>(f) * 4;
    duty[0] += (c[0] != 0.0f || c[1] != 0.0f) ? 1.0 : 0.0;
    duty[1] += (c[2] != 0.0f || c[3] != 0.0f) ? 1.0 : 0.0;
  }
  for (double& d : duty) d /= labels.frames;
  return duty;
}

// Identity of a file's current version: inode and modification time in ns (a rewrite through
// a temporary file and a rename changes both).
struct FileStamp {
  ino_t inode = 0;
  long long mtime_ns = 0;
  bool operator==(const FileStamp&) const = default;
};
FileStamp Stamp(const std::string& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
  return {st.st_ino, static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec};
}

// Runs the CLI; returns its exit code, with stdout and stderr in *out and *err.
int RunCli(const std::string& args, const TempDir& tmp, std::string* out, std::string* err) {
  const std::string out_path = tmp / "cli.stdout", err_path = tmp / "cli.stderr";
  const std::string command = std::string("'") + MOCAPFORGE_BINARY + "' " + args + " > '" + out_path +
                              "' 2> '" + err_path + "'";
  const int status = std::system(command.c_str());
  *out = ReadText(out_path);
  *err = ReadText(err_path);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The number N of "..., N contact values changed" on the stage log line of clip `id`; -1 when
// the line does not say.
int ContactValuesChanged(const std::string& log, const std::string& id) {
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("  " + id + " ", 0) != 0) continue;
    const std::size_t at = line.find(" contact values changed");
    if (at == std::string::npos) return -1;
    const std::size_t start = line.rfind(", ", at);
    return std::stoi(line.substr(start + 2, at - start - 2));
  }
  return -1;
}

// ------------------------------------------------------------------------------------------
// The whole corpus, mirrored, through the stage in-process.

class CorpusLabelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir;
    config_ = new formats::Config(Load(SetUpCopy(*tmp_, kCorpusFiles, /*mirror=*/true)));
    first_ = new PipelineResult(Label(*config_));
  }
  static void TearDownTestSuite() {
    delete first_;
    delete config_;
    delete tmp_;
  }
  static TempDir* tmp_;
  static formats::Config* config_;
  static PipelineResult* first_;
};
TempDir* CorpusLabelTest::tmp_ = nullptr;
formats::Config* CorpusLabelTest::config_ = nullptr;
PipelineResult* CorpusLabelTest::first_ = nullptr;

TEST_F(CorpusLabelTest, EveryClipIsLabelledWithTheAutomaticRules) {
  ASSERT_EQ(first_->ingest.skipped, 0);
  ASSERT_EQ(first_->label.clips.size(), 10u);
  EXPECT_EQ(first_->label.written, 10);
  EXPECT_EQ(first_->label.skipped, 0);
  for (const LabelledClip& c : first_->label.clips) {
    EXPECT_TRUE(c.ok) << c.id << ": " << c.reason;
    EXPECT_EQ(c.gait_source, "auto") << c.id;
    EXPECT_EQ(c.phase_source, "contacts") << c.id;
  }
}

TEST_F(CorpusLabelTest, GaitSharesAreTheIssuesDoneWhen) {
  const auto clips = ById(first_->label);
  for (const std::string& id : {kWalk, kTurn}) {
    for (const std::string& which : {id, MirrorId(id)}) {
      ASSERT_TRUE(clips.count(which)) << which;
      EXPECT_GT(clips.at(which).gait_share[kWalkClass], 0.7) << which;
    }
  }
  for (const std::string& which : {kRun, MirrorId(kRun)}) {
    ASSERT_TRUE(clips.count(which)) << which;
    EXPECT_GT(clips.at(which).gait_share[kJog], 0.5) << which;
  }
  for (const std::string& which : {kWave, MirrorId(kWave)}) {
    ASSERT_TRUE(clips.count(which)) << which;
    EXPECT_GT(clips.at(which).gait_share[kStand], 0.8) << which;
  }
}

TEST_F(CorpusLabelTest, DutyFactorsAreRealistic) {
  // Per foot (heel or toe): walking about 0.55-0.6 (docs/labels.md: 0.55-0.59 measured),
  // running about 0.2 (0.19-0.21: a fast 3.7 m/s run captured at 30 fps), standing 1.
  const std::string& work = config_->output.work;
  for (const std::string& id : {kWalk, kTurn, MirrorId(kWalk), MirrorId(kTurn)}) {
    for (double d : FootDuty(work, id)) {
      EXPECT_GT(d, 0.5) << id;
      EXPECT_LT(d, 0.7) << id;
    }
  }
  for (const std::string& id : {kRun, MirrorId(kRun)}) {
    for (double d : FootDuty(work, id)) {
      EXPECT_GT(d, 0.15) << id;
      EXPECT_LT(d, 0.45) << id;
    }
  }
  for (double d : FootDuty(work, kWave)) EXPECT_GT(d, 0.95);
}

TEST_F(CorpusLabelTest, MirroredClipsHaveTheirFeetSwapped) {
  const auto clips = ById(first_->label);
  for (const std::string& id : {kCmu, kRun, kTurn, kWalk, kWave}) {
    const LabelledClip& a = clips.at(id);
    const LabelledClip& m = clips.at(MirrorId(id));
    ASSERT_EQ(a.frames, m.frames);
    // left heel, left toe, right heel, right toe <-> right heel, right toe, left heel, left toe;
    // allow one frame for rounding at a threshold.
    const double frame = 1.0 / a.frames + 1e-12;
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(m.duty_factor[static_cast<std::size_t>(k)], a.duty_factor[static_cast<std::size_t>((k + 2) % 4)], frame)
          << id << " joint " << k;
    }
    for (int c = 0; c < 5; ++c) {
      EXPECT_NEAR(m.gait_share[static_cast<std::size_t>(c)], a.gait_share[static_cast<std::size_t>(c)], 0.02) << id;
    }
  }
  // The left and right duty factors of the walk differ, so the swap is visible.
  const LabelledClip& walk = clips.at(kWalk);
  EXPECT_NE(walk.duty_factor[0], walk.duty_factor[2]);
}

TEST_F(CorpusLabelTest, ReportHasTheLabelsFields) {
  std::string text = ReadText(config_->output.work + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(text, nullptr, false);
  ASSERT_FALSE(report.is_discarded());
  ASSERT_TRUE(report["stages"].contains("labels"));
  const nlohmann::json& stage = report["stages"]["labels"];
  for (const char* key : {"clips", "written", "up_to_date", "skipped", "seconds", "contact_velocity_mps",
                          "contact_height_m", "contact_velocity_toe_mps", "contact_height_toe_m",
                          "min_contact_s", "min_gap_s"}) {
    EXPECT_TRUE(stage.contains(key)) << key;
  }
  EXPECT_EQ(stage["contact_velocity_mps"], 0.8);
  EXPECT_EQ(stage["contact_velocity_toe_mps"], 0.6);
  ASSERT_EQ(report["clips"].size(), 10u);
  for (const nlohmann::json& clip : report["clips"]) {
    ASSERT_TRUE(clip.contains("labels")) << clip["id"];
    const nlohmann::json& l = clip["labels"];
    for (const char* key : {"frames", "duty_factor", "planted_clearance_m", "velocity_only_extra_frames",
                            "gait_share", "gait_source", "phase_source", "up_to_date"}) {
      EXPECT_TRUE(l.contains(key)) << clip["id"] << " " << key;
    }
    for (const char* foot : {"left_heel", "left_toe", "right_heel", "right_toe"}) {
      EXPECT_TRUE(l["duty_factor"].contains(foot)) << foot;
    }
    double sum = 0.0;
    for (const char* g : {"stand", "walk", "jog", "jump", "crouch"}) sum += l["gait_share"][g].get<double>();
    EXPECT_NEAR(sum, 1.0, 1e-9) << clip["id"];
  }
}

TEST_F(CorpusLabelTest, ASecondRunIsAllUpToDate) {
  const PipelineResult again = Label(*config_);
  EXPECT_EQ(again.ingest.written, 0);
  EXPECT_EQ(again.label.written, 0);
  EXPECT_EQ(again.label.up_to_date, 10);
  // The summaries come back from the files unchanged.
  const auto before = ById(first_->label);
  for (const LabelledClip& c : again.label.clips) {
    EXPECT_TRUE(c.up_to_date) << c.id;
    EXPECT_EQ(c.duty_factor, before.at(c.id).duty_factor) << c.id;
    EXPECT_EQ(c.gait_share, before.at(c.id).gait_share) << c.id;
  }
}

// ------------------------------------------------------------------------------------------
// `contacts` through the CLI: new thresholds relabel without re-ingesting.

TEST(ContactsCommandTest, NewThresholdRewritesLabelsNotClipsAndRepeatingItDoesNothing) {
  TempDir tmp;
  const std::string config = SetUpCopy(tmp, kCorpusFiles, /*mirror=*/true);
  const Strings ids = {kCmu, kRun, kTurn, kWalk, kWave, MirrorId(kCmu), MirrorId(kRun), MirrorId(kTurn),
                       MirrorId(kWalk), MirrorId(kWave)};
  std::string out, err;
  ASSERT_EQ(RunCli("label '" + config + "' -j 2", tmp, &out, &err), 0) << err;
  const std::string work = tmp / "work";
  std::map<std::string, FileStamp> clip_stamps, label_stamps;
  for (const std::string& id : ids) {
    clip_stamps[id] = Stamp(ClipPath(work, id));
    label_stamps[id] = Stamp(LabelsPath(work, id));
  }

  ASSERT_EQ(RunCli("contacts '" + config + "' --velocity 0.3 -j 2", tmp, &out, &err), 0) << err;
  EXPECT_NE(err.find("ingest: all 10 clips up to date"), std::string::npos) << err;
  EXPECT_NE(err.find("label: 10 clips ok (10 written, 0 up to date), 0 skipped"), std::string::npos) << err;
  EXPECT_NE(err.find("contacts: thresholds used: velocity 0.3 m/s"), std::string::npos) << err;
  for (const std::string& id : ids) {
    EXPECT_EQ(Stamp(ClipPath(work, id)), clip_stamps[id]) << id << ": the clip was rewritten";
    EXPECT_NE(Stamp(LabelsPath(work, id)), label_stamps[id]) << id << ": the labels were not rewritten";
    label_stamps[id] = Stamp(LabelsPath(work, id));
  }
  // Lower thresholds than the defaults change the contacts of every moving clip.
  for (const std::string& id : {kCmu, kRun, kTurn, kWalk}) {
    EXPECT_GT(ContactValuesChanged(err, id), 0) << id << "\n" << err;
  }
  EXPECT_EQ(ContactValuesChanged(err, kWave), 0) << err;  // both feet planted throughout

  ASSERT_EQ(RunCli("contacts '" + config + "' --velocity 0.3 -j 2", tmp, &out, &err), 0) << err;
  EXPECT_NE(err.find("ingest: all 10 clips up to date"), std::string::npos) << err;
  EXPECT_NE(err.find("label: all 10 clips up to date"), std::string::npos) << err;
  for (const std::string& id : ids) {
    EXPECT_EQ(Stamp(ClipPath(work, id)), clip_stamps[id]) << id;
    EXPECT_EQ(Stamp(LabelsPath(work, id)), label_stamps[id]) << id;
  }

  // Back to the config's thresholds: relabelled again, still without ingest.
  ASSERT_EQ(RunCli("label '" + config + "' -j 2", tmp, &out, &err), 0) << err;
  EXPECT_NE(err.find("ingest: all 10 clips up to date"), std::string::npos) << err;
  EXPECT_NE(err.find("label: 10 clips ok (10 written, 0 up to date)"), std::string::npos) << err;
}

// ------------------------------------------------------------------------------------------
// `label --eval` against synthetic annotations beside copies of two corpus files.

TEST(LabelEvalTest, PrecisionRecallAndPhaseDifferenceAgainstAnnotationFiles) {
  TempDir tmp;
  const std::string config_path =
      SetUpCopy(tmp, {kCorpus + "/bandai/" + kWalk + ".bvh", kCorpus + "/bandai/" + kRun + ".bvh",
                      kCorpus + "/bandai/" + kTurn + ".bvh"},
                /*mirror=*/false);
  const formats::Config config = Load(config_path);
  PipelineResult labelled = Label(config);
  ASSERT_EQ(labelled.label.written, 3);

  // The walk: "walk" throughout (an interval longer than the clip), and a .phase file that is
  // its own contacts-derived phase, one row per BVH frame (30 fps: canonical frames 0, 2, 4,
  // ...), shifted by 0.1 cycles.
  ClipLabels own;
  ASSERT_TRUE(ReadLabels(LabelsPath(config.output.work, kWalk), &own).ok());
  std::ofstream(tmp / (kWalk + ".labels.csv")) << "start,end,label\n0,100,walk\n";
  {
    std::ofstream phase(tmp / (kWalk + ".phase"));
    char line[64];
    for (int f = 0; f < own.frames; f += 2) {
      const double p = own.phase[static_cast<std::size_t>(f)] + 0.1;
      std::snprintf(line, sizeof line, "%.9f\n", p - std::floor(p));
      phase << line;
    }
  }

  // The run: PFNN's .gait, "run" on each of its 68 BVH frames (merged into jog).
  {
    std::ofstream gait(tmp / (kRun + ".gait"));
    for (int f = 0; f < 68; ++f) gait << "0 0 0 1 0 0 0 0\n";
  }

  LabelEvaluation ev;
  RunOptions options;
  options.quiet = true;
  ASSERT_TRUE(EvaluateLabels(config, options, labelled.ingest.clips, &ev).ok());
  ASSERT_EQ(ev.clips.size(), 3u);
  std::map<std::string, ClipEvaluation> by_id;
  for (const ClipEvaluation& e : ev.clips) by_id[e.id] = e;
  const ClipEvaluation& run = by_id[kRun];
  const ClipEvaluation& walk = by_id[kWalk];
  const ClipEvaluation& turn = by_id[kTurn];
  ASSERT_EQ(walk.id, kWalk);
  EXPECT_TRUE(turn.ok);
  EXPECT_FALSE(turn.annotated());
  ASSERT_TRUE(run.ok) << run.reason;
  EXPECT_EQ(run.gait_reference, "gait-file");
  EXPECT_FALSE(run.phase_reference);
  EXPECT_EQ(run.gait_frames, run.frames);
  EXPECT_EQ(run.gait.support[kJog], run.frames);
  EXPECT_DOUBLE_EQ(run.gait.precision[kJog], 1.0);
  EXPECT_GT(run.gait.recall[kJog], 0.5);
  ASSERT_TRUE(walk.ok) << walk.reason;
  EXPECT_EQ(walk.gait_reference, "labels-csv");
  EXPECT_EQ(walk.gait_frames, own.frames);
  EXPECT_EQ(walk.gait.support[kWalkClass], own.frames);
  EXPECT_DOUBLE_EQ(walk.gait.precision[kWalkClass], 1.0);
  EXPECT_GT(walk.gait.recall[kWalkClass], 0.7);
  EXPECT_EQ(walk.gait.predicted[kWalkClass] + walk.gait.predicted[kStand], own.frames);
  // Odd canonical frames take the next BVH row (frame f + 1): the expected mean is 0.1 plus half
  // a frame's phase advance.
  ASSERT_TRUE(walk.phase_reference);
  double expected = 0.0;
  for (int f = 0; f < own.frames; ++f) {
    const int g = std::min(own.frames - 1 - (own.frames - 1) % 2, f % 2 ? f + 1 : f);
    double d = std::fabs(own.phase[static_cast<std::size_t>(f)] - (own.phase[static_cast<std::size_t>(g)] + 0.1));
    d -= std::floor(d);
    expected += std::min(d, 1.0 - d);
  }
  expected /= own.frames;
  EXPECT_NEAR(walk.phase_mean_abs_diff_cycles, expected, 1e-5);
  EXPECT_NEAR(walk.phase_mean_abs_diff_cycles, 0.1, 0.01);
  EXPECT_EQ(ev.gait_clips, 2);
  EXPECT_EQ(ev.gait_frames, own.frames + run.frames);
  EXPECT_EQ(ev.phase_clips, 1);
  EXPECT_NEAR(ev.phase_mean_abs_diff_cycles, walk.phase_mean_abs_diff_cycles, 1e-12);

  // The CLI prints the same and exits 0.
  std::string out, err;
  ASSERT_EQ(RunCli("label '" + config_path + "' --eval -j 2", tmp, &out, &err), 0) << err;
  EXPECT_NE(out.find("label --eval: 2 of 3 clips have annotation files"), std::string::npos) << out;
  EXPECT_NE(out.find("no annotation files (1): " + kTurn), std::string::npos) << out;
  EXPECT_NE(out.find("gait vs gait-file: " + std::to_string(run.frames) + " frames"), std::string::npos) << out;
  EXPECT_NE(out.find("gait vs labels-csv: " + std::to_string(own.frames) + " frames"), std::string::npos) << out;
  EXPECT_NE(out.find("    walk        1.000"), std::string::npos) << out;
  char phase_line[96];
  std::snprintf(phase_line, sizeof phase_line, "mean absolute difference %.4f cycles",
                walk.phase_mean_abs_diff_cycles);
  EXPECT_NE(out.find(phase_line), std::string::npos) << out;
}

TEST(LabelEvalTest, PhaseDifferenceWrapsAround) {
  const std::vector<double> a = {0.95, 0.0, 0.5, 0.25};
  const std::vector<double> b = {0.05, 0.9, 0.5, 0.75};
  // 0.1, 0.1, 0, 0.5
  EXPECT_NEAR(MeanPhaseDifference(a, b), 0.7 / 4, 1e-12);
  EXPECT_EQ(MeanPhaseDifference({}, {}), 0.0);
}

}  // namespace
}  // namespace mocapforge::pipeline
