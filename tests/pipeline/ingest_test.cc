// The ingest stage (pipeline/ingest.h) end to end on the shared corpus: canonical clips
// (units guessed, Y up, 60 fps, root on the hips role, mirror images), the work-directory
// cache (rerun does nothing, one changed file redoes only its clips, a changed setting redoes
// all), bad clips skipped with their reasons, --strict, the CLI's exit codes, results
// independent of the thread count, explicit scale and z-up files.
#include "pipeline/ingest.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "features/canonical.h"
#include "features/kinematics.h"
#include "formats/bvh.h"
#include "formats/config.h"
#include "formats/file_io.h"
#include "formats/h5_file.h"
#include "formats/sha256.h"
#include "pipeline/clip_files.h"
#include "pipeline/inputs.h"
#include "tests/support/temp_dir.h"

namespace mocapforge::pipeline {
namespace {
namespace fs = std::filesystem;
using Strings = std::vector<std::string>;

// Lexically normal, as the config loader resolves paths.
const std::string kCorpus = fs::path(MOCAPFORGE_CORPUS_DIR).lexically_normal().string();
const std::string kCmu = kCorpus + "/cmu/01_01.bvh";
const std::string kBandaiRun = kCorpus + "/bandai/dataset-2_run_normal_001.bvh";
const std::string kBandaiTurn = kCorpus + "/bandai/dataset-2_walk-turn-left_normal_001.bvh";
const std::string kBandaiWalk = kCorpus + "/bandai/dataset-2_walk_normal_001.bvh";
const std::string kBandaiWave = kCorpus + "/bandai/dataset-2_wave-both-hands_normal_001.bvh";
const Strings kCorpusFiles = {kCmu, kBandaiRun, kBandaiTurn, kBandaiWalk, kBandaiWave};
// Ids of the corpus files when the config lives outside the corpus: the file names.
const Strings kCorpusIds = {"01_01", "dataset-2_run_normal_001", "dataset-2_walk-turn-left_normal_001",
                            "dataset-2_walk_normal_001", "dataset-2_wave-both-hands_normal_001"};

// ------------------------------------------------------------------------------------------
// Helpers.

using TempDir = ::mocapforge::testing::TempDir;  // tests/support/temp_dir.h

std::string Quoted(const std::string& s) { return "\"" + s + "\""; }

std::string TomlList(const Strings& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + Quoted(items[i]);
  return out + "]";
}

// Writes a config into `dir`/config.toml (work directory `dir`/work unless given) and loads
// it the way the CLI does. `input_extra` lines go into [input], `extra` after it.
std::string WriteConfig(const std::string& dir, const Strings& files, const std::string& input_extra,
                        const std::string& extra = "", const std::string& name = "config.toml") {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << "[input]\nfiles = " << TomlList(files) << "\n" << input_extra << "\n"
                      << extra << "\n[output]\nwork = \"work\"\ndir = \"out\"\n";
  return path;
}

formats::Config Load(const std::string& path) {
  formats::Config config;
  const Status s = formats::LoadConfigFile(path, &config);
  EXPECT_TRUE(s.ok()) << s.message();
  return config;
}

IngestResult Ingest(const formats::Config& config, RunOptions options = {}) {
  options.quiet = true;
  IngestResult result;
  const Status s = RunIngest(config, options, &result);
  EXPECT_TRUE(s.ok()) << s.message();
  return result;
}

Strings IdsOf(const IngestResult& r) {
  Strings ids;
  for (const IngestedClip& c : r.clips) ids.push_back(c.id);
  return ids;
}

Strings WithMirrors(const Strings& ids) {
  Strings out;
  for (const std::string& id : ids) {
    out.push_back(id);
    out.push_back(MirrorId(id));
  }
  return out;
}

// Identity of a file's current version: inode and modification time in ns. A rewrite through
// a temporary file and a rename changes both.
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
std::map<std::string, FileStamp> Stamps(const std::string& work, const Strings& ids) {
  std::map<std::string, FileStamp> out;
  for (const std::string& id : ids) out[id] = Stamp(ClipPath(work, id));
  return out;
}

CanonicalClip ReadOk(const std::string& path) {
  CanonicalClip clip;
  const Status s = ReadClip(path, &clip);
  EXPECT_TRUE(s.ok()) << s.message();
  return clip;
}

nlohmann::json ReadJson(const std::string& path) {
  std::string text;
  EXPECT_TRUE(formats::ReadFileInto(path, &text).ok()) << path;
  return nlohmann::json::parse(text, nullptr, false);
}

std::string Sha256Of(const std::string& path) {
  std::string hex;
  EXPECT_TRUE(formats::Sha256File(path, &hex).ok()) << path;
  return hex;
}

double Extent(const features::GlobalMotion& g) {
  double e = 0.0;
  for (const Eigen::Vector3d& p : g.position) e = std::max(e, p.cwiseAbs().maxCoeff());
  return e;
}

// The largest difference between stored global positions and FK of the stored local motion.
double FkMismatch(const CanonicalClip& c) {
  features::GlobalMotion g;
  features::ForwardKinematics(c.skeleton, c.local, &g);
  double worst = 0.0;
  for (std::size_t i = 0; i < g.position.size(); ++i) {
    worst = std::max(worst, (g.position[i] - c.global.position[i]).norm());
  }
  return worst;
}

// p'_j = M p_m(j) with M = diag(-1, 1, 1): the largest deviation over all frames and joints.
double MirrorMismatch(const CanonicalClip& original, const CanonicalClip& mirror) {
  EXPECT_EQ(original.frames(), mirror.frames());
  double worst = 0.0;
  for (int f = 0; f < std::min(original.frames(), mirror.frames()); ++f) {
    for (int j = 0; j < original.local.joints; ++j) {
      const Eigen::Vector3d p = original.global.position[original.global.index(
          f, original.profile.mirror[static_cast<std::size_t>(j)])];
      const Eigen::Vector3d q = mirror.global.position[mirror.global.index(f, j)];
      worst = std::max(worst, (q - Eigen::Vector3d(-p.x(), p.y(), p.z())).norm());
    }
  }
  return worst;
}

formats::BvhFile LoadBvh(const std::string& path) {
  formats::BvhFile file;
  std::string text;
  EXPECT_TRUE(formats::ReadFileInto(path, &text).ok());
  const Status s = formats::ParseBvh(text, path, &file);
  EXPECT_TRUE(s.ok()) << s.message();
  return file;
}

void SaveBvh(const formats::BvhFile& file, const std::string& path) {
  const Status s = formats::WriteBvhFile(file, path);
  ASSERT_TRUE(s.ok()) << s.message();
}

// Removes a leaf joint and its channels; its parent gets an End Site at the joint's offset.
void DropLeaf(formats::BvhFile* file, const std::string& name) {
  int drop = -1;
  for (std::size_t j = 0; j < file->joints.size(); ++j) {
    if (file->joints[j].name == name) drop = static_cast<int>(j);
  }
  ASSERT_GE(drop, 0) << name;
  for (const formats::BvhJoint& j : file->joints) ASSERT_NE(j.parent, drop) << name << " is not a leaf";
  const formats::BvhJoint gone = file->joints[static_cast<std::size_t>(drop)];
  formats::BvhJoint& parent = file->joints[static_cast<std::size_t>(gone.parent)];
  parent.has_end_site = true;
  parent.end_site = gone.offset;
  const std::size_t old_width = file->channel_count;
  const std::size_t width = old_width - gone.channel_count;
  std::vector<double> motion;
  motion.reserve(file->frame_count * width);
  for (std::size_t f = 0; f < file->frame_count; ++f) {
    for (std::size_t c = 0; c < old_width; ++c) {
      if (c >= gone.first_channel && c < gone.first_channel + gone.channel_count) continue;
      motion.push_back(file->motion[f * old_width + c]);
    }
  }
  file->joints.erase(file->joints.begin() + drop);
  for (formats::BvhJoint& j : file->joints) {
    if (j.parent > drop) --j.parent;
    if (j.first_channel > gone.first_channel) j.first_channel -= gone.channel_count;
  }
  file->channel_count = width;
  file->motion = std::move(motion);
}

// Replaces the first number of MOTION row `row` (0-based) in a BVH text by `replacement`.
std::string ReplaceMotionValue(const std::string& text, int row, const std::string& replacement) {
  std::size_t at = text.find("Frame Time");
  EXPECT_NE(at, std::string::npos);
  at = text.find('\n', at) + 1;
  for (int r = 0; r < row; ++r) at = text.find('\n', at) + 1;
  while (text[at] == ' ' || text[at] == '\t') ++at;
  const std::size_t end = text.find_first_of(" \t\r\n", at);
  return text.substr(0, at) + replacement + text.substr(end);
}

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::string ReadText(const std::string& path) {
  std::string text;
  EXPECT_TRUE(formats::ReadFileInto(path, &text).ok()) << path;
  return text;
}

// Runs the CLI; returns its exit code, with stdout and stderr in *out and *err.
int RunCli(const std::string& args, std::string* out, std::string* err, const TempDir& tmp) {
  const std::string out_path = tmp / "cli.stdout", err_path = tmp / "cli.stderr";
  const std::string command =
      std::string("'") + MOCAPFORGE_BINARY + "' " + args + " > '" + out_path + "' 2> '" + err_path + "'";
  const int status = std::system(command.c_str());
  *out = ReadText(out_path);
  *err = ReadText(err_path);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int CountLines(const std::string& text, const std::string& needle) {
  int n = 0;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) n += line.find(needle) != std::string::npos;
  return n;
}

// ------------------------------------------------------------------------------------------
// (a) The whole corpus, mirrored.

class CorpusIngestTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config_path_ = WriteConfig(tmp_.path(), {kCmu, kCorpus + "/bandai/*.bvh"}, "mirror = true");
    config_ = Load(config_path_);
    work_ = config_.output.work;
    ASSERT_EQ(work_, tmp_ / "work");
  }
  TempDir tmp_;
  std::string config_path_;
  formats::Config config_;
  std::string work_;
};

TEST_F(CorpusIngestTest, EveryClipAndItsMirrorAreCanonical) {
  const IngestResult result = Ingest(config_);
  ASSERT_EQ(IdsOf(result), WithMirrors(kCorpusIds));
  EXPECT_EQ(result.written, 10);
  EXPECT_EQ(result.up_to_date, 0);
  EXPECT_EQ(result.skipped, 0);

  std::string settings_hash;
  for (std::size_t k = 0; k < result.clips.size(); ++k) {
    const IngestedClip& c = result.clips[k];
    SCOPED_TRACE(c.id);
    const bool cmu = k < 2;
    ASSERT_TRUE(c.ok) << c.reason;
    EXPECT_FALSE(c.up_to_date);
    EXPECT_EQ(c.mirrored, k % 2 == 1);
    EXPECT_EQ(c.source, kCorpusFiles[k / 2]);
    EXPECT_EQ(c.fps, 60.0);
    EXPECT_EQ(c.source_fps, cmu ? 120.0 : 30.0);  // snapped from .0083333 and 0.0333333
    EXPECT_EQ(c.frames, features::ResampledFrameCount(c.source_frames, c.source_fps, 60.0));
    if (cmu) {
      // 2752 frames in the file; frame 0 is the T-pose CMU's conversions put first (dropped).
      EXPECT_EQ(c.source_frames, 2751);
      EXPECT_EQ(c.frames, 1376);
    } else {
      // No rest pose in front: every frame of the file is kept.
      std::string text;
      formats::BvhFile file;
      ASSERT_TRUE(formats::ReadFileInto(c.source, &text).ok());
      ASSERT_TRUE(formats::ParseBvh(text, c.source, &file).ok());
      EXPECT_EQ(static_cast<std::size_t>(c.source_frames), file.frame_count) << c.source;
      EXPECT_EQ(c.frames, 2 * c.source_frames - 1);
    }
    EXPECT_TRUE(c.scale_guessed);
    EXPECT_EQ(c.unit, cmu ? "cmu" : "centimetres");
    EXPECT_EQ(c.metres_per_unit, cmu ? 0.056444 : 0.01);
    EXPECT_GE(c.standing_height_m, 1.5);
    EXPECT_LE(c.standing_height_m, 2.0);

    // The file agrees with the summary and is self-consistent.
    const CanonicalClip clip = ReadOk(ClipPath(work_, c.id));
    EXPECT_EQ(clip.id, c.id);
    EXPECT_EQ(clip.source, c.source);
    EXPECT_EQ(clip.mirrored, c.mirrored);
    EXPECT_EQ(clip.frames(), c.frames);
    EXPECT_EQ(clip.fps, 60.0);
    EXPECT_EQ(clip.source_fps, c.source_fps);
    EXPECT_EQ(clip.source_frames, c.source_frames);
    EXPECT_EQ(clip.unit, c.unit);
    EXPECT_EQ(clip.metres_per_unit, c.metres_per_unit);
    EXPECT_EQ(clip.standing_height_m, c.standing_height_m);
    EXPECT_EQ(clip.source_up, 'y');
    EXPECT_EQ(clip.source_sha256, Sha256Of(c.source));
    if (settings_hash.empty()) settings_hash = clip.settings_hash;
    EXPECT_EQ(clip.settings_hash, settings_hash) << "one config, one settings hash";
    EXPECT_EQ(clip.settings_hash.size(), 64u);
    EXPECT_EQ(clip.skeleton.joint_count(), cmu ? 31 : 22);
    EXPECT_EQ(clip.global.frames, c.frames);
    EXPECT_LE(FkMismatch(clip), 1e-12) << "/global is FK of /local";

    // Y up, metres: the hips stand about 1 m above the feet and the head above the hips.
    const int hips = clip.profile.hips.index, head = clip.profile.head.index;
    EXPECT_EQ(clip.skeleton.names[static_cast<std::size_t>(hips)], "Hips");
    double hips_height = 0.0, hips_above_feet = 0.0;
    int head_below_hips = 0;
    for (int f = 0; f < clip.frames(); ++f) {
      const double y = clip.global.position[clip.global.index(f, hips)].y();
      double floor = INFINITY;
      for (int j : clip.profile.contact_joints()) floor = std::min(floor, clip.global.position[clip.global.index(f, j)].y());
      hips_height += y;
      hips_above_feet += y - floor;
      head_below_hips += clip.global.position[clip.global.index(f, head)].y() <= y;
    }
    hips_height /= clip.frames();
    hips_above_feet /= clip.frames();
    EXPECT_GT(hips_height, 0.8);
    EXPECT_LT(hips_height, 1.2);
    EXPECT_GT(hips_above_feet, 0.7);
    EXPECT_LT(hips_above_feet, 1.1);
    EXPECT_EQ(head_below_hips, 0);

    if (!cmu) {
      // The Bandai skeleton keeps a static joint_Root at the origin above the Hips, and every
      // joint has position channels: the root trajectory must come from the hips role.
      ASSERT_EQ(clip.skeleton.names[0], "joint_Root");
      EXPECT_EQ(hips, 1);
      double root_moved = 0.0;
      for (int f = 0; f < clip.frames(); ++f) {
        root_moved = std::max(root_moved, clip.global.position[clip.global.index(f, 0)].norm());
      }
      EXPECT_LT(root_moved, 1e-6);
      const Eigen::Vector3d first = clip.global.position[clip.global.index(0, hips)];
      const Eigen::Vector3d last = clip.global.position[clip.global.index(clip.frames() - 1, hips)];
      const double travelled = std::hypot(last.x() - first.x(), last.z() - first.z());
      if (c.source == kBandaiWave) {
        EXPECT_LT(travelled, 0.5) << "waving on the spot";
      } else {
        EXPECT_GT(travelled, 1.0) << "locomotion moves the hips";
      }
    }
  }

  // Mirror images: positions reflected across x = 0 with left and right swapped.
  for (std::size_t k = 0; k < result.clips.size(); k += 2) {
    SCOPED_TRACE(result.clips[k].id);
    const CanonicalClip original = ReadOk(ClipPath(work_, result.clips[k].id));
    const CanonicalClip mirror = ReadOk(ClipPath(work_, result.clips[k + 1].id));
    EXPECT_EQ(mirror.id, MirrorId(original.id));
    EXPECT_TRUE(mirror.mirrored);
    EXPECT_FALSE(original.mirrored);
    EXPECT_EQ(mirror.source, original.source);
    EXPECT_EQ(mirror.source_sha256, original.source_sha256);
    EXPECT_EQ(mirror.skeleton.names, original.skeleton.names);
    EXPECT_LE(MirrorMismatch(original, mirror), 1e-9 * std::max(1.0, Extent(original.global)));
    EXPECT_GT(MirrorMismatch(original, original), 0.01) << "the mirror check must be able to fail";
  }
}

TEST_F(CorpusIngestTest, ReportAndEffectiveConfigAreWritten) {
  const IngestResult result = Ingest(config_);
  const nlohmann::json report = ReadJson(work_ + "/report.json");
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report["format"], "mocapforge-report");
  EXPECT_EQ(report["format_version"], 1);
  EXPECT_EQ(report["stages"]["ingest"]["clips"], 10);
  EXPECT_EQ(report["stages"]["ingest"]["written"], 10);
  EXPECT_EQ(report["stages"]["ingest"]["skipped"], 0);
  ASSERT_TRUE(report["clips"].is_array());
  ASSERT_EQ(report["clips"].size(), 10u);
  const Strings ids = WithMirrors(kCorpusIds);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const nlohmann::json& c = report["clips"][k];
    SCOPED_TRACE(ids[k]);
    EXPECT_EQ(c["id"], ids[k]);
    EXPECT_EQ(c["status"], "ok");
    EXPECT_FALSE(c.contains("reason"));
    EXPECT_EQ(c["source"], kCorpusFiles[k / 2]);
    EXPECT_EQ(c["ingest"]["mirrored"], k % 2 == 1);
    EXPECT_EQ(c["ingest"]["unit"], k < 2 ? "cmu" : "centimetres");
    EXPECT_EQ(c["ingest"]["frames"], result.clips[k].frames);
    EXPECT_EQ(c["ingest"]["fps"], 60.0);
    EXPECT_EQ(c["ingest"]["up_to_date"], false);
  }
  // WORK/config.toml is the effective config and loads back to the same settings.
  formats::Config effective;
  const Status s = formats::LoadConfigFile(work_ + "/config.toml", &effective);
  ASSERT_TRUE(s.ok()) << s.message();
  effective.config_dir = config_.config_dir;
  EXPECT_TRUE(effective == config_);
}

// (b) A rerun with nothing changed does no work.
TEST_F(CorpusIngestTest, ARerunWithNothingChangedWritesNothing) {
  const IngestResult first = Ingest(config_);
  ASSERT_EQ(first.written, 10);
  const Strings ids = WithMirrors(kCorpusIds);
  const auto before = Stamps(work_, ids);
  const IngestResult second = Ingest(config_);
  EXPECT_EQ(second.written, 0);
  EXPECT_EQ(second.up_to_date, 10);
  EXPECT_EQ(second.skipped, 0);
  ASSERT_EQ(IdsOf(second), ids);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const IngestedClip& a = first.clips[k];
    const IngestedClip& b = second.clips[k];
    SCOPED_TRACE(ids[k]);
    EXPECT_TRUE(b.ok);
    EXPECT_TRUE(b.up_to_date);
    // The summary of an up-to-date clip comes from its file and equals the first run's.
    EXPECT_EQ(b.source, a.source);
    EXPECT_EQ(b.mirrored, a.mirrored);
    EXPECT_EQ(b.frames, a.frames);
    EXPECT_EQ(b.fps, a.fps);
    EXPECT_EQ(b.source_fps, a.source_fps);
    EXPECT_EQ(b.source_frames, a.source_frames);
    EXPECT_EQ(b.unit, a.unit);
    EXPECT_EQ(b.metres_per_unit, a.metres_per_unit);
    EXPECT_EQ(b.scale_guessed, a.scale_guessed);
    EXPECT_EQ(b.standing_height_m, a.standing_height_m);
  }
  EXPECT_EQ(Stamps(work_, ids), before) << "an up-to-date clip file was rewritten";
  const nlohmann::json report = ReadJson(work_ + "/report.json");
  ASSERT_EQ(report["clips"].size(), 10u);
  for (const nlohmann::json& c : report["clips"]) EXPECT_EQ(c["ingest"]["up_to_date"], true) << c["id"];
  EXPECT_EQ(report["stages"]["ingest"]["written"], 0);
  EXPECT_EQ(report["stages"]["ingest"]["up_to_date"], 10);
}

// ------------------------------------------------------------------------------------------
// (c) Cache invalidation on a copy of the corpus.

// The four Bandai files (8 clips with mirrors): cheap enough to ingest many times.
// CorpusCacheTest adds the CMU capture.
class CacheTest : public ::testing::Test {
 protected:
  virtual bool WithCmu() const { return false; }
  void SetUp() override {
    fs::create_directories(tmp_ / "in");
    for (std::size_t k = WithCmu() ? 0 : 1; k < kCorpusFiles.size(); ++k) {
      const std::string copy = tmp_ / ("in/" + fs::path(kCorpusFiles[k]).filename().string());
      fs::copy_file(kCorpusFiles[k], copy);
      fs::permissions(copy, fs::perms::owner_write, fs::perm_options::add);
      ids_.push_back("in-" + kCorpusIds[k]);
    }
    all_ = WithMirrors(ids_);
    clips_ = static_cast<int>(all_.size());
  }
  formats::Config Config(const std::string& input_extra = "", const std::string& extra = "") {
    return Load(WriteConfig(tmp_.path(), {"in/*.bvh"}, "mirror = true\n" + input_extra, extra));
  }
  // Position of the input `stem` in ids_, and its copy.
  std::size_t Index(const std::string& stem) const {
    return static_cast<std::size_t>(std::find(ids_.begin(), ids_.end(), "in-" + stem) - ids_.begin());
  }
  std::string Input(const std::string& stem) const { return tmp_ / ("in/" + stem + ".bvh"); }
  std::string Work() const { return tmp_ / "work"; }

  TempDir tmp_;
  Strings ids_;  // in-dataset-2_run_normal_001, ... (in-01_01 first with CMU)
  Strings all_;  // with mirrors
  int clips_ = 0;
};

class CorpusCacheTest : public CacheTest {
 protected:
  bool WithCmu() const override { return true; }
};

TEST_F(CorpusCacheTest, ChangingOneFileRedoesOnlyItsClipAndItsMirror) {
  const formats::Config config = Config();
  const IngestResult first = Ingest(config);
  ASSERT_EQ(IdsOf(first), all_);
  ASSERT_EQ(first.written, 10);
  const auto before = Stamps(Work(), all_);

  // One motion value of the Bandai walk changes.
  const std::size_t w = Index("dataset-2_walk_normal_001");
  ASSERT_EQ(w, 3u);
  const std::string walk = Input("dataset-2_walk_normal_001");
  const std::string text = ReadText(walk);
  const std::string changed = ReplaceMotionValue(text, 100, "12.5");
  ASSERT_NE(changed, text);
  WriteText(walk, changed);
  const CanonicalClip old_walk = ReadOk(ClipPath(Work(), ids_[w]));

  const IngestResult second = Ingest(config);
  ASSERT_EQ(IdsOf(second), all_);
  EXPECT_EQ(second.written, 2);
  EXPECT_EQ(second.up_to_date, 8);
  const auto after = Stamps(Work(), all_);
  for (std::size_t k = 0; k < all_.size(); ++k) {
    SCOPED_TRACE(all_[k]);
    const bool redone = k / 2 == w;
    EXPECT_EQ(second.clips[k].up_to_date, !redone);
    if (redone) {
      EXPECT_NE(after.at(all_[k]), before.at(all_[k]));
    } else {
      EXPECT_EQ(after.at(all_[k]), before.at(all_[k]));
    }
  }
  const CanonicalClip new_walk = ReadOk(ClipPath(Work(), ids_[w]));
  EXPECT_EQ(new_walk.source_sha256, Sha256Of(walk));
  EXPECT_NE(new_walk.source_sha256, old_walk.source_sha256);
  EXPECT_EQ(ReadOk(ClipPath(Work(), MirrorId(ids_[w]))).source_sha256, Sha256Of(walk));
  // The value changed is the first channel of joint_Root (x position) in source frame 100,
  // i.e. canonical frame 200: the whole body moves by 12.5 cm along x there, nowhere else.
  ASSERT_EQ(new_walk.frames(), old_walk.frames());
  const Eigen::Vector3d d = new_walk.global.position[new_walk.global.index(200, 1)] -
                            old_walk.global.position[old_walk.global.index(200, 1)];
  EXPECT_NEAR(d.x(), 0.125, 1e-9);
  EXPECT_NEAR(d.y(), 0.0, 1e-9);
  EXPECT_NEAR(d.z(), 0.0, 1e-9);
  EXPECT_EQ(new_walk.global.position[new_walk.global.index(198, 1)],
            old_walk.global.position[old_walk.global.index(198, 1)]);

  // A third run does nothing again.
  EXPECT_EQ(Ingest(config).written, 0);
}

TEST_F(CacheTest, FreshnessIsByContentNotByModificationTime) {
  const formats::Config config = Config();
  ASSERT_EQ(Ingest(config).written, clips_);
  fs::last_write_time(Input("dataset-2_run_normal_001"), fs::file_time_type::clock::now() + std::chrono::hours(1));
  const IngestResult second = Ingest(config);
  EXPECT_EQ(second.written, 0);
  EXPECT_EQ(second.up_to_date, clips_);
}

TEST_F(CacheTest, ChangingAnIngestSettingRedoesEveryClip) {
  ASSERT_EQ(Ingest(Config()).written, clips_);
  const auto before = Stamps(Work(), all_);
  const IngestResult at30 = Ingest(Config("fps = 30"));
  EXPECT_EQ(at30.written, clips_);
  EXPECT_EQ(at30.up_to_date, 0);
  ASSERT_EQ(IdsOf(at30), all_);
  for (const IngestedClip& c : at30.clips) {
    EXPECT_EQ(c.fps, 30.0) << c.id;
    EXPECT_EQ(c.frames, features::ResampledFrameCount(c.source_frames, c.source_fps, 30.0)) << c.id;
    EXPECT_NE(Stamp(ClipPath(Work(), c.id)), before.at(c.id)) << c.id;
  }
  EXPECT_EQ(at30.clips[0].frames, at30.clips[0].source_frames);  // 30 fps files at 30 fps
  // Back to 60 fps: redone again (the files hold the 30 fps clips now).
  EXPECT_EQ(Ingest(Config()).written, clips_);
  // A rate that needs the same number of frames per clip is still a different clip.
  const IngestResult at60_2 = Ingest(Config("fps = 60.2"));
  EXPECT_EQ(at60_2.written, clips_);
  EXPECT_EQ(at60_2.clips[0].fps, 60.2);
  EXPECT_EQ(Ingest(Config()).written, clips_);
  // An explicit scale, a profile file: each redoes everything.
  const IngestResult explicit_scale = Ingest(Config("scale = 0.01"));
  EXPECT_EQ(explicit_scale.written, clips_);
  EXPECT_EQ(explicit_scale.clips[0].unit, "explicit");
  std::ofstream(tmp_ / "profile.toml") << "# every role inferred\n";
  const IngestResult with_profile = Ingest(Config("profile = \"profile.toml\""));
  EXPECT_EQ(with_profile.written, clips_);
  EXPECT_EQ(Ingest(Config("profile = \"profile.toml\"")).written, 0);
  std::ofstream(tmp_ / "profile.toml") << "# every role inferred, still\n";
  EXPECT_EQ(Ingest(Config("profile = \"profile.toml\"")).written, clips_) << "the profile's text changed";
}

TEST_F(CacheTest, SettingsOfLaterStagesDoNotRedoIngest) {
  ASSERT_EQ(Ingest(Config()).written, clips_);
  EXPECT_EQ(Ingest(Config("", "[labels]\ncontact_velocity = 0.3\ncontact_height = 0.1\n")).written, 0);
  EXPECT_EQ(Ingest(Config("", "[terrain]\nmode = \"fit\"\n")).written, 0);
  // Past frames that do not change the frames a clip needs (the longest stays 40).
  EXPECT_EQ(Ingest(Config("", "[features]\npast_frames = [1, 5, 40]\n")).written, 0);
}

TEST_F(CacheTest, ForceRedoesEveryClip) {
  ASSERT_EQ(Ingest(Config()).written, clips_);
  RunOptions force;
  force.force = true;
  const IngestResult forced = Ingest(Config(), force);
  EXPECT_EQ(forced.written, clips_);
  EXPECT_EQ(forced.up_to_date, 0);
}

TEST_F(CacheTest, AMissingOrDamagedClipFileIsRedone) {
  const formats::Config config = Config();
  ASSERT_EQ(Ingest(config).written, clips_);
  const std::string turn = ids_[Index("dataset-2_walk-turn-left_normal_001")];
  const std::string wave = ids_[Index("dataset-2_wave-both-hands_normal_001")];
  fs::remove(ClipPath(Work(), MirrorId(turn)));
  WriteText(ClipPath(Work(), wave), "not an HDF5 file");
  const IngestResult second = Ingest(config);
  EXPECT_EQ(second.written, 4);  // both clips of each of the two inputs
  EXPECT_EQ(second.up_to_date, clips_ - 4);
  EXPECT_TRUE(fs::exists(ClipPath(Work(), MirrorId(turn))));
  EXPECT_TRUE(ReadOk(ClipPath(Work(), wave)).frames() > 0);
}

TEST_F(CacheTest, TurningMirrorOnAddsTheMirrors) {
  const formats::Config plain = Load(WriteConfig(tmp_.path(), {"in/*.bvh"}, "mirror = false"));
  const IngestResult first = Ingest(plain);
  ASSERT_EQ(IdsOf(first), ids_);
  EXPECT_EQ(first.written, static_cast<int>(ids_.size()));
  for (const std::string& id : ids_) EXPECT_FALSE(fs::exists(ClipPath(Work(), MirrorId(id))));
  const IngestResult mirrored = Ingest(Config());
  ASSERT_EQ(IdsOf(mirrored), all_);
  EXPECT_EQ(mirrored.written, clips_);
}

// BUG (reported, not fixed here): with input.mirror turned off, an up-to-date clip keeps its
// stale <id>~mirror.h5 (ingest.cc only removes the mirror file when it rewrites the clip), so
// WORK/clips/ holds mirror clips that report.json no longer lists. Enable once fixed.
TEST_F(CacheTest, TurningMirrorOffRemovesTheMirrors) {
  ASSERT_EQ(Ingest(Config()).written, clips_);
  const formats::Config plain = Load(WriteConfig(tmp_.path(), {"in/*.bvh"}, "mirror = false"));
  const IngestResult second = Ingest(plain);
  ASSERT_EQ(IdsOf(second), ids_);
  for (const std::string& id : ids_) {
    EXPECT_TRUE(fs::exists(ClipPath(Work(), id))) << id;
    EXPECT_FALSE(fs::exists(ClipPath(Work(), MirrorId(id)))) << id;
  }
}

TEST_F(CacheTest, TurningMirrorOffListsOnlyTheOriginals) {
  ASSERT_EQ(Ingest(Config()).written, clips_);
  const formats::Config plain = Load(WriteConfig(tmp_.path(), {"in/*.bvh"}, "mirror = false"));
  const IngestResult second = Ingest(plain);
  ASSERT_EQ(IdsOf(second), ids_);
  EXPECT_EQ(second.written, 0);
  const nlohmann::json report = ReadJson(Work() + "/report.json");
  ASSERT_EQ(report["clips"].size(), ids_.size());
  for (std::size_t k = 0; k < ids_.size(); ++k) EXPECT_EQ(report["clips"][k]["id"], ids_[k]);
}

// ------------------------------------------------------------------------------------------
// (d) Bad clips.

class BadClipsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fs::create_directories(tmp_ / "bad");
    // The good one.
    fs::copy_file(kBandaiRun, Path("a_good"));
    const std::string run_text = ReadText(kBandaiRun);
    const formats::BvhFile run = LoadBvh(kBandaiRun);
    // Malformed: the hierarchy stops in the middle of an OFFSET.
    WriteText(Path("b_malformed"), "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0\n");
    // Too short: 20 frames at 30 fps are 39 frames at 60 fps; the windows need 112.
    formats::BvhFile short_file = run;
    short_file.frame_count = 20;
    short_file.motion.resize(20 * short_file.channel_count);
    SaveBvh(short_file, Path("c_short"));
    // A NaN in a motion row.
    WriteText(Path("d_nan"), ReplaceMotionValue(run_text, 10, "nan"));
    // Millimetres... times a thousand: no known unit gives a human height.
    formats::BvhFile huge = run;
    for (formats::BvhJoint& j : huge.joints) {
      for (double& v : j.offset) v *= 1e5;
      for (double& v : j.end_site) v *= 1e5;
    }
    for (std::size_t f = 0; f < huge.frame_count; ++f) {
      for (const formats::BvhJoint& j : huge.joints) {
        for (std::size_t c = 0; c < j.channel_count; ++c) {
          if (formats::IsPosition(j.channels[c])) huge.motion[f * huge.channel_count + j.first_channel + c] *= 1e5;
        }
      }
    }
    SaveBvh(huge, Path("e_huge"));
    // No toe joints: the feet end in End Sites, and the toe roles cannot be inferred (a
    // missing head falls back to the top of the spine, a missing toe does not).
    formats::BvhFile no_toes = run;
    DropLeaf(&no_toes, "Toes_L");
    DropLeaf(&no_toes, "Toes_R");
    SaveBvh(no_toes, Path("f_notoes"));
  }
  std::string Path(const std::string& stem) const { return tmp_ / ("bad/" + stem + ".bvh"); }
  formats::Config Config(const std::string& input_extra = "mirror = true") {
    config_path_ = WriteConfig(tmp_.path(), {"bad/*.bvh", "bad/g_gone.bvh"}, input_extra);
    return Load(config_path_);
  }
  const IngestedClip* Find(const IngestResult& r, const std::string& id) const {
    for (const IngestedClip& c : r.clips) {
      if (c.id == id) return &c;
    }
    return nullptr;
  }

  TempDir tmp_;
  std::string config_path_;
};

TEST_F(BadClipsTest, EachBadClipIsSkippedWithItsReasonAndTheGoodOneIsWritten) {
  const formats::Config config = Config();
  IngestResult result;
  RunOptions options;
  options.quiet = true;
  const Status status = RunIngest(config, options, &result);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(IdsOf(result), (Strings{"bad-a_good", "bad-a_good~mirror", "bad-b_malformed", "bad-c_short",
                                    "bad-d_nan", "bad-e_huge", "bad-f_notoes", "bad-g_gone"}));
  EXPECT_EQ(result.written, 2);
  EXPECT_EQ(result.skipped, 6);
  EXPECT_TRUE(fs::exists(ClipPath(config.output.work, "bad-a_good")));
  EXPECT_TRUE(fs::exists(ClipPath(config.output.work, "bad-a_good~mirror")));

  // The expected phrase of each reason; every reason names the file and is one line.
  const std::map<std::string, std::string> phrases = {
      {"bad-b_malformed", "expected"},
      {"bad-c_short", "too short: 39 frames at 60 fps (0.65 s), the feature windows need 112"},
      {"bad-d_nan", "finite"},
      {"bad-e_huge", "cannot guess the length unit"},
      {"bad-f_notoes", "no joint for role 'left_toe' (set roles.left_toe in the profile); no joint for "
                       "role 'right_toe' (set roles.right_toe in the profile)"},
      {"bad-g_gone", "no such file"},
  };
  for (const auto& [id, phrase] : phrases) {
    SCOPED_TRACE(id);
    const IngestedClip* c = Find(result, id);
    ASSERT_NE(c, nullptr);
    EXPECT_FALSE(c->ok);
    EXPECT_NE(c->reason.find(phrase), std::string::npos) << c->reason;
    EXPECT_EQ(c->reason.find('\n'), std::string::npos) << c->reason;
    EXPECT_FALSE(fs::exists(ClipPath(config.output.work, id)));
    EXPECT_FALSE(fs::exists(ClipPath(config.output.work, MirrorId(id))));
  }
  // Where the parser found the defect: file:line:column.
  EXPECT_EQ(Find(result, "bad-d_nan")->reason.rfind(Path("d_nan") + ":", 0), 0u) << Find(result, "bad-d_nan")->reason;
  EXPECT_EQ(Find(result, "bad-b_malformed")->reason.rfind(Path("b_malformed") + ":", 0), 0u);
  EXPECT_NE(Find(result, "bad-c_short")->reason.find(Path("c_short")), std::string::npos);
  EXPECT_NE(Find(result, "bad-e_huge")->reason.find(Path("e_huge")), std::string::npos);
  EXPECT_NE(Find(result, "bad-g_gone")->reason.find(Path("g_gone")), std::string::npos);

  const nlohmann::json report = ReadJson(config.output.work + "/report.json");
  ASSERT_EQ(report["clips"].size(), 8u);
  int skipped = 0;
  for (const nlohmann::json& c : report["clips"]) {
    const IngestedClip* r = Find(result, c["id"].get<std::string>());
    ASSERT_NE(r, nullptr);
    if (r->ok) {
      EXPECT_EQ(c["status"], "ok");
      continue;
    }
    ++skipped;
    EXPECT_EQ(c["status"], "skipped");
    EXPECT_EQ(c["reason"], r->reason);
    EXPECT_EQ(c["skipped_by"], "ingest");
    EXPECT_EQ(c["source"], r->source);
  }
  EXPECT_EQ(skipped, 6);
  EXPECT_EQ(report["stages"]["ingest"]["skipped"], 6);
}

// BUG (reported, not fixed here): a missing role's reason does not name the file, unlike every
// other skip reason (InferProfile knows no source name and ingest.cc passes its message on as
// is). Enable once fixed.
TEST_F(BadClipsTest, AMissingRoleReasonNamesTheFile) {
  const IngestResult result = Ingest(Config());
  const IngestedClip* c = Find(result, "bad-f_notoes");
  ASSERT_NE(c, nullptr);
  EXPECT_NE(c->reason.find(Path("f_notoes")), std::string::npos) << c->reason;
}

TEST_F(BadClipsTest, StrictFailsWithTheFirstBadClipsReason) {
  const formats::Config config = Config();
  IngestResult result;
  RunOptions options;
  options.quiet = true;
  options.strict = true;
  const Status status = RunIngest(config, options, &result);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.kind(), ErrorKind::kBadInput);
  EXPECT_EQ(status.ExitCode(), 3);
  EXPECT_EQ(status.message().rfind(Path("b_malformed") + ":", 0), 0u) << status.message();
  // The batch was still recorded.
  const nlohmann::json report = ReadJson(config.output.work + "/report.json");
  EXPECT_EQ(report["stages"]["ingest"]["skipped"], 6);
}

TEST_F(BadClipsTest, CliExitCodesAndSkipLines) {
  Config();
  std::string out, err;
  // Some clips skipped: exit 1, one line per skipped clip on stderr.
  EXPECT_EQ(RunCli("ingest '" + config_path_ + "'", &out, &err, tmp_), 1) << err;
  for (const char* id : {"bad-b_malformed", "bad-c_short", "bad-d_nan", "bad-e_huge", "bad-f_notoes", "bad-g_gone"}) {
    EXPECT_EQ(CountLines(err, std::string("skipped ") + id + ": "), 1) << id << "\n" << err;
  }
  EXPECT_NE(err.find("too short: 39 frames"), std::string::npos) << err;
  // --strict: exit 3.
  EXPECT_EQ(RunCli("ingest --strict '" + config_path_ + "'", &out, &err, tmp_), 3) << err;
  EXPECT_NE(err.find(Path("b_malformed")), std::string::npos) << err;
  // --quiet keeps stderr free of skip lines but not the exit code.
  EXPECT_EQ(RunCli("ingest --quiet '" + config_path_ + "'", &out, &err, tmp_), 1) << err;
  EXPECT_EQ(CountLines(err, "skipped bad-"), 0) << err;
}

TEST(IngestCliTest, ExitCodesOnGoodInputAndBadConfigs) {
  TempDir tmp;
  std::string out, err;
  const std::string good = WriteConfig(tmp.path(), {kBandaiRun, kBandaiTurn}, "mirror = true");
  EXPECT_EQ(RunCli("ingest '" + good + "'", &out, &err, tmp), 0) << err;
  EXPECT_TRUE(fs::exists(tmp / "work/clips/dataset-2_run_normal_001~mirror.h5"));
  // The rerun says that there was nothing to do.
  EXPECT_EQ(RunCli("ingest '" + good + "'", &out, &err, tmp), 0) << err;
  EXPECT_NE(err.find("up to date"), std::string::npos) << err;

  // A config error: exit 2, naming the file and the line.
  const std::string bad = tmp / "bad.toml";
  WriteText(bad, "[input]\nfiles = [\"x.bvh\"]\nfps = \"fast\"\n");
  EXPECT_EQ(RunCli("ingest '" + bad + "'", &out, &err, tmp), 2) << err;
  EXPECT_NE(err.find(bad + ":3:"), std::string::npos) << err;
  // A missing config file, a pattern that matches nothing, a bad option: exit 2.
  EXPECT_EQ(RunCli("ingest '" + (tmp / "nope.toml") + "'", &out, &err, tmp), 2) << err;
  EXPECT_NE(err.find("nope.toml"), std::string::npos) << err;
  const std::string none = WriteConfig(tmp.path(), {"nothing/*.bvh"}, "", "", "none.toml");
  EXPECT_EQ(RunCli("ingest '" + none + "'", &out, &err, tmp), 2) << err;
  EXPECT_NE(err.find("nothing/*.bvh"), std::string::npos) << err;
  EXPECT_EQ(RunCli("ingest --threads=-1 '" + good + "'", &out, &err, tmp), 2) << err;
  EXPECT_EQ(RunCli("ingest", &out, &err, tmp), 2) << err;
}

TEST(IngestTest, NoInputsIsAConfigError) {
  TempDir tmp;
  const formats::Config config = Load(WriteConfig(tmp.path(), {"none/*.bvh"}, ""));
  IngestResult result;
  const Status s = RunIngest(config, RunOptions{.quiet = true}, &result);
  EXPECT_EQ(s.kind(), ErrorKind::kConfig);
  EXPECT_EQ(s.ExitCode(), 2);
}

// ------------------------------------------------------------------------------------------
// (e) Results do not depend on the thread count.

TEST(IngestTest, OneAndTwoThreadsGiveIdenticalClips) {
  TempDir tmp;
  fs::create_directories(tmp / "one");
  fs::create_directories(tmp / "two");
  const Strings files = {kCmu, kCorpus + "/bandai/*.bvh"};
  const formats::Config one = Load(WriteConfig(tmp / "one", files, "mirror = true"));
  const formats::Config two = Load(WriteConfig(tmp / "two", files, "mirror = true"));
  RunOptions o1, o2;
  o1.threads = 1;
  o2.threads = 2;
  const IngestResult r1 = Ingest(one, o1);
  const IngestResult r2 = Ingest(two, o2);
  ASSERT_EQ(IdsOf(r1), WithMirrors(kCorpusIds));
  ASSERT_EQ(IdsOf(r2), IdsOf(r1));
  for (const std::string& id : IdsOf(r1)) {
    SCOPED_TRACE(id);
    std::unique_ptr<formats::H5Reader> a, b;
    ASSERT_TRUE(formats::H5Reader::Open(ClipPath(one.output.work, id), &a).ok());
    ASSERT_TRUE(formats::H5Reader::Open(ClipPath(two.output.work, id), &b).ok());
    for (const char* dataset : {"/global/positions", "/global/rotations", "/local/translations",
                                "/local/rotations", "/skeleton/offsets", "/skeleton/end_sites"}) {
      std::vector<double> da, db;
      std::vector<std::uint64_t> sa, sb;
      ASSERT_TRUE(a->ReadFloat64(dataset, &da, &sa).ok()) << dataset;
      ASSERT_TRUE(b->ReadFloat64(dataset, &db, &sb).ok()) << dataset;
      EXPECT_EQ(sa, sb) << dataset;
      ASSERT_EQ(da.size(), db.size()) << dataset;
      EXPECT_EQ(std::memcmp(da.data(), db.data(), da.size() * sizeof(double)), 0) << dataset;
    }
    double ha = 0, hb = 0;
    ASSERT_TRUE(a->GetAttribute("/", "standing_height_m", &ha).ok());
    ASSERT_TRUE(b->GetAttribute("/", "standing_height_m", &hb).ok());
    EXPECT_EQ(ha, hb);
  }
  // The reports list the same clips in the same order with the same figures.
  nlohmann::json j1 = ReadJson(one.output.work + "/report.json");
  nlohmann::json j2 = ReadJson(two.output.work + "/report.json");
  for (nlohmann::json* j : {&j1, &j2}) {
    (*j)["stages"]["ingest"].erase("seconds");
    for (nlohmann::json& c : (*j)["clips"]) c.erase("source");
  }
  EXPECT_EQ(j1, j2);
}

// ------------------------------------------------------------------------------------------
// (f) Explicit scale; z-up files.

TEST(IngestTest, AnExplicitScaleOverridesTheGuess) {
  TempDir tmp;
  fs::create_directories(tmp / "auto");
  fs::create_directories(tmp / "cm");
  fs::create_directories(tmp / "double");
  const formats::Config guessed = Load(WriteConfig(tmp / "auto", {kBandaiTurn}, ""));
  const formats::Config cm = Load(WriteConfig(tmp / "cm", {kBandaiTurn}, "scale = 0.01"));
  const formats::Config twice = Load(WriteConfig(tmp / "double", {kBandaiTurn}, "scale = 0.02"));
  const IngestResult rg = Ingest(guessed), rc = Ingest(cm), rd = Ingest(twice);
  ASSERT_EQ(rg.clips.size(), 1u);
  ASSERT_EQ(rc.clips.size(), 1u);
  ASSERT_EQ(rd.clips.size(), 1u);
  EXPECT_EQ(rg.clips[0].unit, "centimetres");
  EXPECT_TRUE(rg.clips[0].scale_guessed);
  EXPECT_EQ(rc.clips[0].unit, "explicit");
  EXPECT_FALSE(rc.clips[0].scale_guessed);
  EXPECT_EQ(rc.clips[0].metres_per_unit, 0.01);
  EXPECT_EQ(rd.clips[0].unit, "explicit");
  EXPECT_EQ(rd.clips[0].metres_per_unit, 0.02);
  const std::string id = "dataset-2_walk-turn-left_normal_001";
  const CanonicalClip g = ReadOk(ClipPath(guessed.output.work, id));
  const CanonicalClip c = ReadOk(ClipPath(cm.output.work, id));
  const CanonicalClip d = ReadOk(ClipPath(twice.output.work, id));
  EXPECT_FALSE(c.scale_guessed);
  EXPECT_EQ(c.unit, "explicit");
  EXPECT_NE(c.settings_hash, g.settings_hash);
  // The same factor gives the same clip, bit for bit; twice the factor, twice the lengths.
  ASSERT_EQ(c.global.position.size(), g.global.position.size());
  ASSERT_EQ(d.global.position.size(), g.global.position.size());
  for (std::size_t i = 0; i < g.global.position.size(); ++i) {
    ASSERT_EQ(c.global.position[i], g.global.position[i]) << i;
    ASSERT_LE((d.global.position[i] - 2.0 * g.global.position[i]).norm(), 1e-12 * (1.0 + g.global.position[i].norm()));
  }
  EXPECT_NEAR(d.standing_height_m, 2.0 * g.standing_height_m, 1e-9);
}

TEST(IngestTest, AZUpFileGivesTheSameCanonicalClipAsItsYUpOriginal) {
  // joint_Root of the Bandai files sits still at the origin with zero rotation; rotating it
  // +90 degrees about x stands the capture up along +z. Read with up = "z", the canonical
  // clip must be the original's.
  TempDir tmp;
  formats::BvhFile file = LoadBvh(kBandaiRun);
  ASSERT_EQ(file.joints[0].name, "joint_Root");
  ASSERT_EQ(file.joints[0].channel_count, 6);
  ASSERT_EQ(file.joints[0].channels[4], formats::BvhChannel::kXrotation);
  for (std::size_t f = 0; f < file.frame_count; ++f) {
    for (int c = 0; c < 6; ++c) ASSERT_EQ(file.motion[f * file.channel_count + static_cast<std::size_t>(c)], 0.0);
    file.motion[f * file.channel_count + 4] = 90.0;
  }
  fs::create_directories(tmp / "y");
  fs::create_directories(tmp / "z");
  SaveBvh(file, tmp / "z/run.bvh");
  const formats::Config y_config = Load(WriteConfig(tmp / "y", {kBandaiRun}, "mirror = true"));
  const formats::Config z_config = Load(WriteConfig(tmp / "z", {"run.bvh"}, "mirror = true\nup = \"z\""));
  const IngestResult ry = Ingest(y_config), rz = Ingest(z_config);
  ASSERT_EQ(ry.clips.size(), 2u);
  ASSERT_EQ(rz.clips.size(), 2u);
  ASSERT_TRUE(rz.clips[0].ok) << rz.clips[0].reason;
  EXPECT_EQ(rz.clips[0].unit, "centimetres");
  for (int k = 0; k < 2; ++k) {
    const CanonicalClip y = ReadOk(ClipPath(y_config.output.work, ry.clips[static_cast<std::size_t>(k)].id));
    const CanonicalClip z = ReadOk(ClipPath(z_config.output.work, rz.clips[static_cast<std::size_t>(k)].id));
    EXPECT_EQ(y.source_up, 'y');
    EXPECT_EQ(z.source_up, 'z');
    ASSERT_EQ(z.frames(), y.frames());
    double worst = 0.0;
    for (std::size_t i = 0; i < y.global.position.size(); ++i) {
      worst = std::max(worst, (z.global.position[i] - y.global.position[i]).norm());
    }
    EXPECT_LE(worst, 1e-9) << (k ? "mirror" : "original");
    EXPECT_NEAR(z.standing_height_m, y.standing_height_m, 1e-9);
  }
}

TEST(IngestTest, ATooLongFeatureWindowMakesShortClipsTooShort) {
  // RequiredFrames follows the config: 60 fps with past frames up to 40 need 112 frames;
  // past frames up to 100 need 101 + 50 + 2 = 153, more than the 135 of the Bandai run.
  formats::Config config;
  EXPECT_EQ(RequiredFrames(config), 112);
  config.features.past_frames = {1, 50, 100};
  EXPECT_EQ(RequiredFrames(config), 153);
  config.input.fps = 30;
  config.features.past_frames = {1, 10, 20};
  EXPECT_EQ(RequiredFrames(config), 30 + 25 + 2);

  TempDir tmp;
  const formats::Config long_windows =
      Load(WriteConfig(tmp.path(), {kBandaiRun, kBandaiTurn}, "", "[features]\npast_frames = [1, 50, 100]\n"));
  const IngestResult r = Ingest(long_windows);
  ASSERT_EQ(r.clips.size(), 2u);
  EXPECT_FALSE(r.clips[0].ok);
  EXPECT_NE(r.clips[0].reason.find("too short: 135 frames at 60 fps (2.25 s), the feature windows need 153"),
            std::string::npos)
      << r.clips[0].reason;
  EXPECT_TRUE(r.clips[1].ok) << r.clips[1].reason;  // 203 frames
  EXPECT_EQ(r.clips[1].frames, 203);
}


// ------------------------------------------------------------------------------------------
// Run-level failures and profiles.

TEST(IngestTest, AnUnwritableWorkDirectoryFailsTheRun) {
  TempDir tmp;
  WriteText(tmp / "file", "not a directory");
  formats::Config config = Load(WriteConfig(tmp.path(), {kBandaiRun}, ""));
  config.output.work = tmp / "file/work";
  IngestResult result;
  const Status s = RunIngest(config, RunOptions{.quiet = true}, &result);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.kind(), ErrorKind::kIo);
  EXPECT_NE(s.message().find(tmp / "file/work"), std::string::npos) << s.message();
  EXPECT_TRUE(result.clips.empty());
}

TEST(IngestTest, AnUnreadableProfileIsAConfigError) {
  TempDir tmp;
  const formats::Config config = Load(WriteConfig(tmp.path(), {kBandaiRun}, "profile = \"missing.toml\""));
  IngestResult result;
  const Status s = RunIngest(config, RunOptions{.quiet = true}, &result);
  EXPECT_EQ(s.kind(), ErrorKind::kConfig);
  EXPECT_NE(s.message().find("missing.toml"), std::string::npos) << s.message();
}

TEST(IngestTest, AProfileFileSetsTheRolesOfEveryClip) {
  TempDir tmp;
  const formats::Config config =
      Load(WriteConfig(tmp.path(), {kCmu}, "profile = \"" + std::string(MOCAPFORGE_SAMPLES_DIR) + "/profiles/cmu31.toml\""));
  const IngestResult r = Ingest(config);
  ASSERT_EQ(r.clips.size(), 1u);
  ASSERT_TRUE(r.clips[0].ok) << r.clips[0].reason;
  const CanonicalClip clip = ReadOk(ClipPath(config.output.work, r.clips[0].id));
  EXPECT_EQ(clip.profile.left_hip.name, "LeftUpLeg");
  EXPECT_EQ(clip.profile.left_toe.name, "LeftToeBase");
  // The Bandai skeleton has none of these names: skipped with the profile's reason.
  const formats::Config bandai = Load(WriteConfig(
      tmp.path(), {kBandaiRun}, "profile = \"" + std::string(MOCAPFORGE_SAMPLES_DIR) + "/profiles/cmu31.toml\"", "",
      "bandai.toml"));
  const IngestResult rb = Ingest(bandai);
  ASSERT_EQ(rb.clips.size(), 1u);
  EXPECT_FALSE(rb.clips[0].ok);
  EXPECT_NE(rb.clips[0].reason.find("cmu31.toml"), std::string::npos) << rb.clips[0].reason;
}

TEST(IngestTest, AClipThatTurnsBadIsReportedSkippedOnTheRerun) {
  TempDir tmp;
  fs::copy_file(kBandaiRun, tmp / "run.bvh");
  fs::copy_file(kBandaiTurn, tmp / "turn.bvh");
  fs::permissions(tmp / "run.bvh", fs::perms::owner_write, fs::perm_options::add);
  const formats::Config config = Load(WriteConfig(tmp.path(), {"*.bvh"}, ""));
  ASSERT_EQ(Ingest(config).written, 2);
  WriteText(tmp / "run.bvh", ReplaceMotionValue(ReadText(tmp / "run.bvh"), 3, "inf"));
  const IngestResult second = Ingest(config);
  ASSERT_EQ(IdsOf(second), (Strings{"run", "turn"}));
  EXPECT_FALSE(second.clips[0].ok);
  EXPECT_NE(second.clips[0].reason.find("finite"), std::string::npos) << second.clips[0].reason;
  EXPECT_TRUE(second.clips[1].up_to_date);
  EXPECT_EQ(second.skipped, 1);
  const nlohmann::json report = ReadJson(config.output.work + "/report.json");
  EXPECT_EQ(report["clips"][0]["status"], "skipped");
  EXPECT_EQ(report["clips"][1]["status"], "ok");
}

// BUG (reported, not fixed here): an up-to-date clip is summarised from its file
// (ingest.cc, SummaryFromFile), so its source is the path it was ingested from, even when the
// input now lives elsewhere; report.json then names a file that is gone. Enable once fixed.
TEST(IngestTest, UpToDateClipsReportTheirCurrentSourcePath) {
  // Inputs outside the config directory are identified by file name, so moving them keeps
  // their ids and their content hashes: the clips stay up to date, and the summary must point
  // at where the file is now (later stages look for annotation files beside it).
  TempDir tmp;
  fs::create_directories(tmp / "cfg");
  fs::create_directories(tmp / "old");
  fs::copy_file(kBandaiRun, tmp / "old/run.bvh");
  const formats::Config before = Load(WriteConfig(tmp / "cfg", {tmp / "old/*.bvh"}, ""));
  ASSERT_EQ(Ingest(before).written, 1);
  fs::rename(tmp / "old", tmp / "new");
  const formats::Config after = Load(WriteConfig(tmp / "cfg", {tmp / "new/*.bvh"}, ""));
  const IngestResult r = Ingest(after);
  ASSERT_EQ(r.clips.size(), 1u);
  EXPECT_EQ(r.clips[0].id, "run");
  EXPECT_EQ(r.clips[0].source, tmp / "new/run.bvh");
  const nlohmann::json report = ReadJson(after.output.work + "/report.json");
  EXPECT_EQ(report["clips"][0]["source"], tmp / "new/run.bvh");
}

// BUG (reported, not fixed here): ingest mirrors with the profile's map without checking
// features::IsValidMirrorMap. A profile whose pairs do not follow the tree (Hand_L with
// LowerArm_R: their parents LowerArm_L and UpperArm_R are not a pair) passes ResolveProfile,
// and the mirror clip is written though its forward kinematics is not the reflection of the
// original (0.66 m off on the Bandai run). The clip should be skipped with a reason naming the
// pair, or the mirror be right. Enable once fixed.
TEST(IngestTest, AMirrorMapThatBreaksTheTreeIsNotUsed) {
  TempDir tmp;
  WriteText(tmp / "profile.toml", "[mirror]\npairs = [[\"Hand_L\", \"LowerArm_R\"]]\n");
  const formats::Config config = Load(WriteConfig(tmp.path(), {kBandaiRun}, "mirror = true\nprofile = \"profile.toml\""));
  const IngestResult r = Ingest(config);
  ASSERT_FALSE(r.clips.empty());
  if (!r.clips[0].ok) {
    // The first joint where the tree breaks: the pair took LowerArm_R away from LowerArm_L.
    EXPECT_NE(r.clips[0].reason.find("mirror pairs do not mirror the skeleton's tree (joint 'LowerArm_L'"),
              std::string::npos)
        << r.clips[0].reason;
    return;
  }
  ASSERT_EQ(r.clips.size(), 2u);
  const CanonicalClip original = ReadOk(ClipPath(config.output.work, r.clips[0].id));
  const CanonicalClip mirror = ReadOk(ClipPath(config.output.work, r.clips[1].id));
  EXPECT_LE(MirrorMismatch(original, mirror), 1e-9);
}

}  // namespace
}  // namespace mocapforge::pipeline
