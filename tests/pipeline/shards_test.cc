// End-to-end tests of the shard stage (DESIGN.md sections 6, 7, 10, 11; docs/format.md): a build
// of samples/demo.toml read back with the HDF5 C++ API directly (an independent reader of the
// format): datasets, dtypes, shapes against the layout JSON, attributes, the normalisation
// (mean 0, std = w x column std / block-mean std); byte-identical shards on 1 and 2 threads; the
// split by clip with each mirror beside its original; a clip of another skeleton skipped with its
// reason; a rerun with nothing changed is up to date. Regressions of issue #7: skipped clips in
// report.json, stats.h5 and report.json in the up-to-date check, stale shards removed before the
// manifest, leftovers of killed runs removed, the split over the clips that have rows; and
// compressed shards (chunks filtered on all threads) equal to uncompressed ones.
#include <gtest/gtest.h>

#include <H5Cpp.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/config.h"
#include "formats/sha256.h"
#include "pipeline/dataset_files.h"
#include "pipeline/inputs.h"
#include "pipeline/stages.h"
#include "inspect/verify.h"
#include "tests/support/temp_dir.h"

namespace mocapforge {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- helpers ----------------------------------------------------------------------------

using ScratchDir = ::mocapforge::testing::TempDir;  // tests/support/temp_dir.h

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteAll(const std::string& path, const std::string& data) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << data;
}

std::string Problems(const inspect::VerifyResult& r) {
  std::string s;
  for (const inspect::VerifyProblem& p : r.problems) s += inspect::FormatProblem(p) + "\n";
  return s;
}

// Names of the files of `dir` that a reader would take for shards.
std::set<std::string> ShardLikeFiles(const std::string& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if ((n.rfind("train-", 0) == 0 || n.rfind("val-", 0) == 0) && e.path().extension() == ".h5") names.insert(n);
  }
  return names;
}

// samples/ copied into `root`/samples, and its demo config (output in root/out/demo, work in
// root/work/demo: the demo's paths are relative to the config file).
formats::Config DemoConfig(const std::string& root) {
  fs::copy(MOCAPFORGE_SAMPLES_DIR, root + "/samples", fs::copy_options::recursive);
  formats::Config config;
  const Status s = formats::LoadConfigFile(root + "/samples/demo.toml", &config);
  EXPECT_TRUE(s.ok()) << s.message();
  return config;
}

// Several clips: the corpus capture and the samples excerpt (two originals), mirrored, small
// shards; with `other_skeleton` also a Bandai capture (22 joints). Output in root/out, work in
// root/work.
formats::Config CorpusConfig(const std::string& root, bool other_skeleton) {
  const std::string corpus = MOCAPFORGE_CORPUS_DIR, samples = MOCAPFORGE_SAMPLES_DIR;
  std::string files;
  files += "\"" + corpus + "/cmu/01_01.bvh\", \"" + samples + "/cmu/01_01_excerpt.bvh\"";
  if (other_skeleton) files += ", \"" + corpus + "/bandai/dataset-2_walk_normal_001.bvh\"";
  const std::string text = "[input]\nfiles = [" + files +
                           "]\nprofile = \"auto\"\nmirror = true\n"
                           "[output]\ndir = \"out\"\nwork = \"work\"\nshard_rows = 1000\n"
                           "val_fraction = 0.1\nseed = 1\n";
  formats::Config config;
  const Status s = formats::LoadConfig(text, "corpus.toml", &config, root);
  EXPECT_TRUE(s.ok()) << s.message();
  return config;
}

Status Build(const formats::Config& config, int threads, pipeline::PipelineResult* result) {
  pipeline::RunOptions options;
  options.threads = threads;
  options.quiet = true;
  return pipeline::RunPipeline(config, options, pipeline::Stage::kShards, {}, result);
}

// ---- HDF5 reading (H5Cpp directly) --------------------------------------------------------

struct DatasetInfo {
  std::vector<hsize_t> dims;
  H5T_class_t type_class = H5T_NO_CLASS;
  std::size_t type_size = 0;
  bool little_endian = false;
  bool is_signed = false;
};

DatasetInfo Info(const H5::H5File& file, const std::string& name) {
  DatasetInfo info;
  H5::DataSet set = file.openDataSet(name);
  H5::DataSpace space = set.getSpace();
  info.dims.resize(static_cast<std::size_t>(space.getSimpleExtentNdims()));
  space.getSimpleExtentDims(info.dims.data());
  H5::DataType type = set.getDataType();
  info.type_class = type.getClass();
  info.type_size = type.getSize();
  if (info.type_class == H5T_FLOAT) {
    info.little_endian = set.getFloatType().getOrder() == H5T_ORDER_LE;
  } else if (info.type_class == H5T_INTEGER) {
    const H5::IntType it = set.getIntType();
    info.little_endian = info.type_size == 1 || it.getOrder() == H5T_ORDER_LE;
    info.is_signed = it.getSign() != H5T_SGN_NONE;
  }
  return info;
}

template <typename T>
std::vector<T> ReadAllValues(const H5::H5File& file, const std::string& name, const H5::PredType& type) {
  H5::DataSet set = file.openDataSet(name);
  const hssize_t n = set.getSpace().getSimpleExtentNpoints();
  std::vector<T> values(static_cast<std::size_t>(n));
  if (n > 0) set.read(values.data(), type);
  return values;
}

std::vector<float> Floats(const H5::H5File& f, const std::string& name) {
  return ReadAllValues<float>(f, name, H5::PredType::NATIVE_FLOAT);
}
std::vector<double> Doubles(const H5::H5File& f, const std::string& name) {
  return ReadAllValues<double>(f, name, H5::PredType::NATIVE_DOUBLE);
}
std::vector<std::uint32_t> UInt32s(const H5::H5File& f, const std::string& name) {
  return ReadAllValues<std::uint32_t>(f, name, H5::PredType::NATIVE_UINT32);
}
std::vector<std::int32_t> Int32s(const H5::H5File& f, const std::string& name) {
  return ReadAllValues<std::int32_t>(f, name, H5::PredType::NATIVE_INT32);
}

std::string StringAttribute(const H5::H5File& file, const std::string& name) {
  H5::Attribute attr = file.openAttribute(name);
  std::string value;
  attr.read(attr.getStrType(), value);
  return value;
}

json Manifest(const std::string& dir) { return json::parse(ReadAll(dir + "/manifest.json")); }

// Shard names of one split, from the manifest.
std::vector<std::string> ShardPaths(const std::string& dir, const std::string& split) {
  std::vector<std::string> paths;
  const json manifest = Manifest(dir);
  for (const json& s : manifest["shards"]) {
    if (s["split"] == split) paths.push_back(dir + "/" + s["name"].get<std::string>());
  }
  return paths;
}

// ---- the demo build, read back --------------------------------------------------------------

class DemoShards : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    H5::Exception::dontPrint();
    root_ = new ScratchDir;
    config_ = new formats::Config(DemoConfig(root_->path()));
    pipeline::PipelineResult result;
    const Status s = Build(*config_, 2, &result);
    ASSERT_TRUE(s.ok()) << s.message();
    ASSERT_EQ(pipeline::SkippedClips(result), 0);
  }
  static void TearDownTestSuite() {
    delete config_;
    delete root_;
  }
  static std::string Out() { return config_->output.dir; }

  static ScratchDir* root_;
  static formats::Config* config_;
};
ScratchDir* DemoShards::root_ = nullptr;
formats::Config* DemoShards::config_ = nullptr;

TEST_F(DemoShards, DirectoryHoldsTheDatasetFiles) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(Out())) names.insert(e.path().filename().string());
  EXPECT_TRUE(names.count("manifest.json"));
  EXPECT_TRUE(names.count("stats.h5"));
  EXPECT_TRUE(names.count("report.json"));
  EXPECT_TRUE(names.count("train-00000.h5"));
  for (const std::string& n : names) EXPECT_EQ(n.find(".tmp-"), std::string::npos) << n;
  const json m = Manifest(Out());
  EXPECT_EQ(m["format"], "mocapforge-dataset");
  EXPECT_EQ(m["format_version"], 1);
  EXPECT_EQ(m["layout"]["name"], "mcst");
  std::int64_t rows = 0;
  for (const json& s : m["shards"]) {
    const std::string path = Out() + "/" + s["name"].get<std::string>();
    std::string sha;
    ASSERT_TRUE(formats::Sha256File(path, &sha).ok());
    EXPECT_EQ(sha, s["sha256"]);
    EXPECT_EQ(fs::file_size(path), s["bytes"].get<std::uint64_t>());
    rows += s["rows"].get<std::int64_t>();
  }
  EXPECT_EQ(rows, m["totals"]["train_rows"].get<std::int64_t>() + m["totals"]["val_rows"].get<std::int64_t>());
  EXPECT_GT(rows, 500);
  EXPECT_TRUE(inspect::VerifyDataset(Out()).ok());
}

TEST_F(DemoShards, DatasetsDtypesAndShapesMatchTheLayout) {
  H5::H5File f(Out() + "/train-00000.h5", H5F_ACC_RDONLY);
  const json layout = json::parse(StringAttribute(f, "layout"));
  const int x_dim = layout["x_dim"], y_dim = layout["y_dim"];
  EXPECT_EQ(layout["name"], "mcst");
  EXPECT_FALSE(layout["has_phase"].get<bool>());

  // Blocks: contiguous, shape product = width; mcst with cmu31: fine past [5, 31, 6] first,
  // the trajectory blocks 2x12 + 2x12 + 3x12 + 5x12 = 144 columns last.
  for (const char* side : {"x", "y"}) {
    int next = 0;
    for (const json& b : layout[side]) {
      EXPECT_EQ(b["start"].get<int>(), next) << b["name"];
      int product = 1;
      for (int d : b["shape"]) product *= d;
      EXPECT_EQ(product, b["stop"].get<int>() - b["start"].get<int>()) << b["name"];
      EXPECT_TRUE(b["norm"] == "joint" || b["norm"] == "other");
      EXPECT_TRUE(b.contains("channel_groups"));
      EXPECT_TRUE(b.contains("description"));
      next = b["stop"];
    }
    EXPECT_EQ(next, std::string(side) == "x" ? x_dim : y_dim);
  }
  const json& fine = layout["x"][0];
  EXPECT_EQ(fine["name"], "fine_past");
  EXPECT_EQ(fine["shape"], json::array({5, 31, 6}));
  EXPECT_EQ(fine["norm"], "joint");
  EXPECT_EQ(layout["x"][1]["name"], "coarse_past");
  EXPECT_EQ(layout["x"][1]["shape"][0], 5);
  EXPECT_EQ(layout["x"][1]["shape"][2], 6);
  int trajectory = 0;
  for (const json& b : layout["x"]) {
    if (b["name"].get<std::string>().rfind("trajectory_", 0) == 0) trajectory += b["stop"].get<int>() - b["start"].get<int>();
  }
  EXPECT_EQ(trajectory, 144);
  EXPECT_EQ(layout["x"].back()["stop"], x_dim);

  const DatasetInfo x = Info(f, "/X"), y = Info(f, "/Y");
  ASSERT_EQ(x.dims.size(), 2u);
  const hsize_t n = x.dims[0];
  EXPECT_EQ(x.dims, (std::vector<hsize_t>{n, static_cast<hsize_t>(x_dim)}));
  EXPECT_EQ(y.dims, (std::vector<hsize_t>{n, static_cast<hsize_t>(y_dim)}));
  for (const DatasetInfo& d : {x, y}) {
    EXPECT_EQ(d.type_class, H5T_FLOAT);
    EXPECT_EQ(d.type_size, 4u);
    EXPECT_TRUE(d.little_endian);
  }
  EXPECT_FALSE(f.nameExists("/P"));  // mcst has no phase
  const std::map<std::string, std::size_t> per_row = {{"/clip", 4}, {"/frame", 4}, {"/mirrored", 1}, {"/gait", 1}, {"/terrain", 2}};
  for (const auto& [name, size] : per_row) {
    const DatasetInfo d = Info(f, name);
    EXPECT_EQ(d.dims, (std::vector<hsize_t>{n})) << name;
    EXPECT_EQ(d.type_class, H5T_INTEGER) << name;
    EXPECT_EQ(d.type_size, size) << name;
    EXPECT_FALSE(d.is_signed) << name;
    EXPECT_TRUE(d.little_endian) << name;
  }
  for (const auto& [name, dim] : std::map<std::string, int>{{"/norm/X_mean", x_dim}, {"/norm/X_std", x_dim},
                                                             {"/norm/Y_mean", y_dim}, {"/norm/Y_std", y_dim}}) {
    const DatasetInfo d = Info(f, name);
    EXPECT_EQ(d.dims, (std::vector<hsize_t>{static_cast<hsize_t>(dim)})) << name;
    EXPECT_EQ(d.type_class, H5T_FLOAT) << name;
    EXPECT_EQ(d.type_size, 4u) << name;
  }

  // Root attributes.
  EXPECT_EQ(StringAttribute(f, "format"), "mocapforge-shard");
  {
    H5::Attribute a = f.openAttribute("format_version");
    std::int32_t v = 0;
    ASSERT_EQ(a.getSpace().getSimpleExtentNpoints(), 1);
    a.read(H5::PredType::NATIVE_INT32, &v);
    EXPECT_EQ(v, 1);
  }
  EXPECT_EQ(StringAttribute(f, "version"), MOCAPFORGE_VERSION);
  const std::string config_text = StringAttribute(f, "config");
  formats::Config reloaded;
  EXPECT_TRUE(formats::LoadConfig(config_text, "config attribute", &reloaded).ok()) << config_text;
  const json clips = json::parse(StringAttribute(f, "clips"));
  ASSERT_EQ(clips.size(), 2u);  // the excerpt and its mirror
  for (std::size_t k = 0; k < clips.size(); ++k) {
    EXPECT_EQ(clips[k]["id"], k);
    for (const char* key : {"path", "sha256", "fps", "frames", "name", "mirrored", "split"}) {
      EXPECT_TRUE(clips[k].contains(key)) << key;
    }
    EXPECT_EQ(clips[k]["fps"], 60.0);
  }
  // Per-row columns in range.
  const std::vector<std::uint32_t> clip = UInt32s(f, "/clip"), frame = UInt32s(f, "/frame");
  const auto mirrored = ReadAllValues<std::uint8_t>(f, "/mirrored", H5::PredType::NATIVE_UINT8);
  const auto gait = ReadAllValues<std::uint8_t>(f, "/gait", H5::PredType::NATIVE_UINT8);
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_LT(clip[i], clips.size());
    EXPECT_LT(frame[i], clips[clip[i]]["frames"].get<std::uint32_t>());
    EXPECT_EQ(mirrored[i] != 0, clips[clip[i]]["mirrored"].get<bool>());
    EXPECT_LT(gait[i], 5);
  }
}

// Per column of the normalised training rows: mean ~ 0, and std = w x sigma_c / m_g where sigma_c
// is the column's std (stats.h5: sqrt(m2 / count)) and m_g the mean std of its channel group in
// the block (block_mean); so the mean column std of each channel group is w (0.1 for the joint
// blocks, 1 for the others). Columns of a group whose mean std is below min_std keep std 1 / w.
TEST_F(DemoShards, NormalisationGivesMeanZeroAndWeightedBlockStd) {
  H5::H5File stats(Out() + "/stats.h5", H5F_ACC_RDONLY);
  H5::H5File shard(Out() + "/train-00000.h5", H5F_ACC_RDONLY);
  const json layout = json::parse(StringAttribute(shard, "layout"));
  ASSERT_EQ(ShardPaths(Out(), "train").size(), 1u);
  ASSERT_TRUE(ShardPaths(Out(), "val").empty());  // one original: it stays in training

  for (const char* side : {"X", "Y"}) {
    SCOPED_TRACE(side);
    const std::string g = std::string("/") + side;
    const std::vector<float> values = Floats(shard, g);
    const std::vector<double> count = Doubles(stats, g + "/count");
    const std::vector<double> m2 = Doubles(stats, g + "/m2");
    const std::vector<std::int32_t> zero = Int32s(stats, g + "/zero_std_columns");
    const std::set<int> zero_set(zero.begin(), zero.end());
    ASSERT_EQ(count.size(), 1u);
    const std::size_t dim = m2.size();
    const std::size_t n = values.size() / dim;
    ASSERT_EQ(static_cast<double>(n), count[0]);
    // Stored normalisation equals stats.h5's, bit for bit.
    EXPECT_EQ(Floats(shard, "/norm/" + std::string(side) + "_std"), Floats(stats, g + "/std"));
    EXPECT_EQ(Floats(shard, "/norm/" + std::string(side) + "_mean"), Floats(stats, g + "/mean_used"));
    const std::vector<float> stored_std = Floats(stats, g + "/std");

    std::vector<double> mean(dim, 0.0), sd(dim, 0.0);
    for (std::size_t r = 0; r < n; ++r) {
      for (std::size_t c = 0; c < dim; ++c) mean[c] += static_cast<double>(values[r * dim + c]);
    }
    for (double& m : mean) m /= static_cast<double>(n);
    for (std::size_t r = 0; r < n; ++r) {
      for (std::size_t c = 0; c < dim; ++c) {
        const double d = static_cast<double>(values[r * dim + c]) - mean[c];
        sd[c] += d * d;
      }
    }
    for (double& s : sd) s = std::sqrt(s / static_cast<double>(n));

    for (const json& b : layout[std::string(side) == "X" ? "x" : "y"]) {
      const std::string name = b["name"];
      SCOPED_TRACE(name);
      const int start = b["start"], stop = b["stop"];
      const int last = b["shape"].back();
      const double w = b["norm"] == "joint" ? config_->stats.joint_weight : config_->stats.other_weight;
      double max_abs_mean = 0.0;
      for (int c = start; c < stop; ++c) max_abs_mean = std::max(max_abs_mean, std::abs(mean[static_cast<std::size_t>(c)]));
      EXPECT_LT(max_abs_mean, 1e-3);

      std::vector<std::vector<int>> groups = b["channel_groups"].get<std::vector<std::vector<int>>>();
      if (groups.empty()) {
        groups.emplace_back();
        for (int k = 0; k < last; ++k) groups.back().push_back(k);
      }
      for (const std::vector<int>& group : groups) {
        std::vector<int> columns;
        for (int c = start; c < stop; ++c) {
          if (std::find(group.begin(), group.end(), (c - start) % last) != group.end()) columns.push_back(c);
        }
        ASSERT_FALSE(columns.empty());
        if (zero_set.count(columns.front())) {
          // A constant group: std 1 / w stored, values 0.
          for (int c : columns) {
            EXPECT_TRUE(zero_set.count(c));
            EXPECT_FLOAT_EQ(stored_std[static_cast<std::size_t>(c)], static_cast<float>(1.0 / w));
            EXPECT_LT(sd[static_cast<std::size_t>(c)], 1e-6);
          }
          continue;
        }
        double group_raw = 0.0, group_norm = 0.0;
        for (int c : columns) {
          group_raw += std::sqrt(m2[static_cast<std::size_t>(c)] / count[0]);
          group_norm += sd[static_cast<std::size_t>(c)];
        }
        group_raw /= static_cast<double>(columns.size());
        group_norm /= static_cast<double>(columns.size());
        // Block-level: the group's mean column std is the weight.
        EXPECT_NEAR(group_norm, w, 1e-3 * w) << "channel group starting at column " << columns.front();
        // Per column: w x sigma_c / m_g.
        for (int c : columns) {
          const double expected = w * std::sqrt(m2[static_cast<std::size_t>(c)] / count[0]) / group_raw;
          EXPECT_NEAR(sd[static_cast<std::size_t>(c)], expected, 1e-3 * w) << "column " << c;
        }
      }
    }
  }
}

// ---- several clips: split, skips, determinism, up to date ---------------------------------------

TEST(CorpusShards, SplitKeepsClipsAndMirrorsTogetherAndSkipsAnotherSkeleton) {
  H5::Exception::dontPrint();
  ScratchDir root;
  const formats::Config config = CorpusConfig(root.path(), /*other_skeleton=*/true);
  pipeline::PipelineResult result;
  const Status s = Build(config, 2, &result);
  ASSERT_TRUE(s.ok()) << s.message();

  // The Bandai clip and its mirror (22 joints) are skipped with a reason, the build goes on.
  ASSERT_EQ(result.shards.skipped.size(), 2u);
  for (const auto& [id, reason] : result.shards.skipped) {
    EXPECT_NE(id.find("dataset-2_walk_normal_001"), std::string::npos) << id;
    EXPECT_NE(reason.find("dataset-2_walk_normal_001.bvh"), std::string::npos) << reason;
    EXPECT_NE(reason.find("another layout"), std::string::npos) << reason;
    EXPECT_NE(reason.find("one dataset needs one skeleton"), std::string::npos) << reason;
  }
  EXPECT_EQ(pipeline::SkippedClips(result), 2);  // exit code 1
  const std::string out = config.output.dir;
  ASSERT_TRUE(fs::exists(out + "/manifest.json"));
  EXPECT_TRUE(inspect::VerifyDataset(out).ok());

  // Both splits have rows; every clip's rows are in one split, a mirror in its original's.
  const json m = Manifest(out);
  EXPECT_GT(m["totals"]["train_rows"].get<int>(), 0);
  EXPECT_GT(m["totals"]["val_rows"].get<int>(), 0);
  EXPECT_EQ(m["totals"]["train_clips"], 2);
  EXPECT_EQ(m["totals"]["val_clips"], 2);
  std::map<std::string, std::set<std::string>> splits_of_clip;  // clip name -> splits of its rows
  json clips;
  for (const char* split : {"train", "val"}) {
    for (const std::string& path : ShardPaths(out, split)) {
      H5::H5File f(path, H5F_ACC_RDONLY);
      clips = json::parse(StringAttribute(f, "clips"));
      for (std::uint32_t c : UInt32s(f, "/clip")) {
        ASSERT_LT(c, clips.size());
        splits_of_clip[clips[c]["name"].get<std::string>()].insert(split);
      }
    }
  }
  ASSERT_EQ(clips.size(), 4u);  // the skipped clips are not in the table
  ASSERT_EQ(splits_of_clip.size(), 4u);
  for (const json& c : clips) {
    const std::string name = c["name"];
    EXPECT_EQ(name.find("dataset-2"), std::string::npos);
    ASSERT_EQ(splits_of_clip[name].size(), 1u) << name << " has rows in both splits";
    EXPECT_EQ(*splits_of_clip[name].begin(), c["split"].get<std::string>()) << name;
    const std::string original = pipeline::OriginalId(name);
    ASSERT_TRUE(splits_of_clip.count(original)) << name;
    EXPECT_EQ(splits_of_clip[name], splits_of_clip[original]) << name << " is not in " << original << "'s split";
    EXPECT_EQ(c["mirrored"].get<bool>(), original != name);
  }

  // A rerun with nothing changed is up to date and leaves the files as they were.
  const std::string manifest_before = ReadAll(out + "/manifest.json");
  const auto shard_time = fs::last_write_time(out + "/train-00000.h5");
  pipeline::PipelineResult again;
  ASSERT_TRUE(Build(config, 2, &again).ok());
  EXPECT_TRUE(again.shards.up_to_date);
  EXPECT_EQ(again.ingest.written, 0);
  EXPECT_EQ(again.label.written, 0);
  EXPECT_EQ(again.features.written, 0);
  EXPECT_EQ(again.shards.shards.size(), m["shards"].size());
  EXPECT_EQ(ReadAll(out + "/manifest.json"), manifest_before);
  EXPECT_EQ(fs::last_write_time(out + "/train-00000.h5"), shard_time);
}

// DESIGN.md section 11: a skipped clip has its one-line reason in report.json. Regression: the
// shard stage printed the reason but left the clip "ok" in report.json.
TEST(CorpusShards, ClipOfAnotherSkeletonIsSkippedInReport) {
  ScratchDir root;
  const formats::Config config = CorpusConfig(root.path(), /*other_skeleton=*/true);
  pipeline::PipelineResult result;
  ASSERT_TRUE(Build(config, 2, &result).ok());
  const json report = json::parse(ReadAll(config.output.dir + "/report.json"));
  int skipped = 0;
  for (const json& c : report["clips"]) {
    if (c["id"].get<std::string>().find("dataset-2_walk_normal_001") == std::string::npos) continue;
    EXPECT_EQ(c["status"], "skipped") << c.dump();
    EXPECT_NE(c.value("reason", "").find("another layout"), std::string::npos) << c.dump();
    EXPECT_EQ(c.value("skipped_by", ""), "shards") << c.dump();
    ++skipped;
  }
  EXPECT_EQ(skipped, 2);
  // The clips of the dataset are "ok", with their rows and split.
  int ok = 0;
  for (const json& c : report["clips"]) {
    if (c["id"].get<std::string>().find("dataset-2_walk_normal_001") != std::string::npos) continue;
    EXPECT_EQ(c["status"], "ok") << c.dump();
    EXPECT_GT(c["shards"]["rows"].get<int>(), 0) << c.dump();
    EXPECT_TRUE(c["shards"]["split"] == "train" || c["shards"]["split"] == "val") << c.dump();
    ++ok;
  }
  EXPECT_EQ(ok, 4);
  // The work directory's report says the same.
  const json work_report = json::parse(ReadAll(config.output.work + "/report.json"));
  EXPECT_EQ(work_report["clips"], report["clips"]);
}

// DESIGN.md section 10: byte-identical shards whatever the thread count. The shards hold the
// effective config (with resolved paths), so both builds run at the same paths, one after the
// other, each from an empty work directory.
TEST(CorpusShards, OneAndTwoThreadsGiveByteIdenticalShards) {
  ScratchDir root;
  const formats::Config config = CorpusConfig(root.path(), /*other_skeleton=*/false);
  const std::string out = config.output.dir, work = config.output.work;
  pipeline::PipelineResult one, two;
  ASSERT_TRUE(Build(config, 1, &one).ok());
  fs::rename(out, root / "out-j1");
  fs::rename(work, root / "work-j1");
  ASSERT_TRUE(Build(config, 2, &two).ok());
  EXPECT_FALSE(two.shards.up_to_date);
  EXPECT_EQ(two.ingest.written, 4);  // nothing was reused

  const std::string manifest1 = ReadAll(root / "out-j1/manifest.json");
  EXPECT_EQ(ReadAll(out + "/manifest.json"), manifest1);  // so every sha256 too
  const json m = json::parse(manifest1);
  ASSERT_GE(m["shards"].size(), 3u);
  for (const json& s : m["shards"]) {
    const std::string name = s["name"];
    EXPECT_EQ(ReadAll(out + "/" + name), ReadAll(root / ("out-j1/" + name))) << name;
  }
  EXPECT_EQ(ReadAll(out + "/stats.h5"), ReadAll(root / "out-j1/stats.h5"));
}


// ---- regressions of issue #7 -------------------------------------------------------------------

// (b) stats.h5 and report.json are part of "up to date": a missing or changed stats.h5, or a
// missing or unreadable report.json, is rewritten (the same bytes for stats.h5, the shards kept),
// with the manifest, and verify passes again. Regression: the check looked at the shards only.
TEST(CorpusShards, MissingOrChangedStatsOrReportIsRewritten) {
  H5::Exception::dontPrint();
  ScratchDir root;
  const formats::Config config = CorpusConfig(root.path(), /*other_skeleton=*/false);
  const std::string out = config.output.dir;
  pipeline::PipelineResult first;
  ASSERT_TRUE(Build(config, 2, &first).ok());
  const std::string stats = ReadAll(out + "/stats.h5");
  const std::string manifest = ReadAll(out + "/manifest.json");
  const auto shard_time = fs::last_write_time(out + "/train-00000.h5");
  const std::vector<std::pair<std::string, std::function<void()>>> damages = {
      {"stats.h5 missing", [&] { fs::remove(out + "/stats.h5"); }},
      {"stats.h5 changed",
       [&] {
         std::string bytes = stats;
         bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x01);
         WriteAll(out + "/stats.h5", bytes);
       }},
      {"report.json missing", [&] { fs::remove(out + "/report.json"); }},
      {"report.json truncated", [&] { WriteAll(out + "/report.json", "{\"format\": \"mocapforge-rep"); }},
  };
  for (const auto& [what, damage] : damages) {
    SCOPED_TRACE(what);
    damage();
    pipeline::PipelineResult again;
    ASSERT_TRUE(Build(config, 2, &again).ok());
    EXPECT_TRUE(again.shards.up_to_date);
    EXPECT_TRUE(again.shards.repaired);
    EXPECT_EQ(ReadAll(out + "/stats.h5"), stats);
    EXPECT_EQ(ReadAll(out + "/manifest.json"), manifest);
    EXPECT_EQ(fs::last_write_time(out + "/train-00000.h5"), shard_time);
    const inspect::VerifyResult v = inspect::VerifyDataset(out);
    EXPECT_TRUE(v.ok()) << Problems(v);
    pipeline::PipelineResult third;
    ASSERT_TRUE(Build(config, 2, &third).ok());
    EXPECT_TRUE(third.shards.up_to_date);
    EXPECT_FALSE(third.shards.repaired);
  }
}

// (c) A build with fewer shards than the one before removes the earlier shards before it writes
// the manifest, so a directory with a manifest never holds an unlisted shard. The manifest's
// write is made to fail (its temporary name, manifest.json.tmp-<this pid>, is a directory): at
// that moment the stale shards must already be gone. Regression: they were removed after it.
TEST(CorpusShards, ShardsOfABiggerEarlierBuildAreRemovedBeforeTheManifest) {
  H5::Exception::dontPrint();
  ScratchDir root;
  formats::Config config = CorpusConfig(root.path(), /*other_skeleton=*/false);
  const std::string out = config.output.dir;
  config.output.shard_rows = 300;
  pipeline::PipelineResult many;
  ASSERT_TRUE(Build(config, 2, &many).ok());
  const std::set<std::string> before = ShardLikeFiles(out);
  ASSERT_GE(before.size(), 8u);

  config.output.shard_rows = 1000;
  const std::string blocker = out + "/manifest.json.tmp-" + std::to_string(::getpid());
  fs::create_directories(blocker + "/in-the-way");
  pipeline::PipelineResult failed;
  EXPECT_FALSE(Build(config, 2, &failed).ok());
  EXPECT_FALSE(fs::exists(out + "/manifest.json"));
  const std::set<std::string> at_failure = ShardLikeFiles(out);
  fs::remove_all(blocker);

  pipeline::PipelineResult fewer;
  ASSERT_TRUE(Build(config, 2, &fewer).ok());
  std::set<std::string> listed;
  const json manifest = Manifest(out);
  for (const json& s : manifest["shards"]) listed.insert(s["name"].get<std::string>());
  EXPECT_LT(listed.size(), before.size());
  EXPECT_EQ(at_failure, listed) << "shards of the earlier build were still there when the manifest was due";
  EXPECT_EQ(ShardLikeFiles(out), listed);
  const inspect::VerifyResult v = inspect::VerifyDataset(out);
  EXPECT_TRUE(v.ok()) << Problems(v);
}

// (d) Files "<name>.tmp-<pid>" of a process that is gone (a killed run) are removed by the next
// build, in the output directory and in the work directory; those of a live process are not.
// Regression: they stayed for ever.
TEST(CorpusShards, TemporaryFilesOfAKilledRunAreRemoved) {
  H5::Exception::dontPrint();
  ScratchDir root;
  const formats::Config config = CorpusConfig(root.path(), /*other_skeleton=*/false);
  const std::string out = config.output.dir, work = config.output.work;
  pipeline::PipelineResult first;
  ASSERT_TRUE(Build(config, 2, &first).ok());
  const pid_t gone = ::fork();
  if (gone == 0) ::_exit(0);
  ASSERT_GT(gone, 0);
  ASSERT_EQ(::waitpid(gone, nullptr, 0), gone);
  const std::string dead = ".tmp-" + std::to_string(gone);
  const std::string id = first.features.clips.front().id;
  const std::vector<std::string> leftovers = {
      out + "/train-00001.h5" + dead, out + "/manifest.json" + dead, out + "/stats.h5" + dead,
      work + "/report.json" + dead,   work + "/clips/" + id + ".h5" + dead,
      work + "/clips/" + id + ".features.h5" + dead,
      // The terrain stage's shared files. Regression: a build killed while writing a generated
      // map left it (found by the kill test in verify_test.cc).
      work + "/terrain/patches.h5" + dead, work + "/terrain/generated/map_002_steps.txt" + dead};
  fs::create_directories(work + "/terrain/generated");
  const std::string live = out + "/train-00002.h5.tmp-" + std::to_string(::getpid());
  for (const std::string& p : leftovers) WriteAll(p, "half a file");
  WriteAll(live, "being written");

  pipeline::PipelineResult again;
  ASSERT_TRUE(Build(config, 2, &again).ok());
  EXPECT_TRUE(again.shards.up_to_date);
  EXPECT_EQ(again.shards.temporary_removed, static_cast<int>(leftovers.size()));
  for (const std::string& p : leftovers) EXPECT_FALSE(fs::exists(p)) << p;
  EXPECT_TRUE(fs::exists(live));
  fs::remove(live);
  const inspect::VerifyResult v = inspect::VerifyDataset(out);
  EXPECT_TRUE(v.ok()) << Problems(v);
}

// (e) The split is decided over the clips that have rows: with three captures of which one cannot
// be read, and a seed that orders the unreadable one first, the one validation slot goes to a
// clip with rows. Regression: the unreadable clip took it and the validation split was empty.
TEST(CorpusShards, SkippedClipTakesNoValidationSlot) {
  H5::Exception::dontPrint();
  ScratchDir root;
  fs::create_directories(root / "captures");
  fs::copy_file(std::string(MOCAPFORGE_CORPUS_DIR) + "/cmu/01_01.bvh", root / "captures/a.bvh");
  fs::copy_file(std::string(MOCAPFORGE_SAMPLES_DIR) + "/cmu/01_01_excerpt.bvh", root / "captures/b.bvh");
  WriteAll(root / "captures/c.bvh", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n");
  const std::string text =
      "[input]\nfiles = [\"captures/*.bvh\"]\nprofile = \"auto\"\nmirror = true\n"
      "[output]\ndir = \"out\"\nwork = \"work\"\nshard_rows = 1000\nval_fraction = 0.1\nseed = 1\n";
  formats::Config config;
  ASSERT_TRUE(formats::LoadConfig(text, "captures.toml", &config, root.path()).ok());
  std::vector<std::string> unmatched, ids;
  for (const pipeline::InputFile& in : pipeline::ExpandInputs(config.input.files, config.config_dir, &unmatched)) {
    ids.push_back(in.id);
  }
  ASSERT_EQ(ids.size(), 3u);
  const std::string bad = ids[2];
  ASSERT_EQ(bad.back(), 'c') << bad;
  std::uint64_t seed = 1;
  while (!(pipeline::SplitKey(bad, seed) < pipeline::SplitKey(ids[0], seed) &&
           pipeline::SplitKey(bad, seed) < pipeline::SplitKey(ids[1], seed))) {
    ++seed;
  }
  config.output.seed = seed;
  // Over every input, the unreadable clip would be the one validation group.
  const std::vector<bool> over_inputs = pipeline::SplitClips(ids, config.output.val_fraction, seed);
  ASSERT_EQ(over_inputs, (std::vector<bool>{false, false, true}));

  pipeline::PipelineResult result;
  ASSERT_TRUE(Build(config, 2, &result).ok());
  EXPECT_EQ(pipeline::SkippedClips(result), 1);  // an unreadable input gives no mirror either
  EXPECT_EQ(result.shards.val_clips, 2);          // one original and its mirror
  EXPECT_EQ(result.shards.train_clips, 2);
  EXPECT_GT(result.shards.val_rows, 0);
  const json m = Manifest(config.output.dir);
  EXPECT_GT(m["totals"]["val_rows"].get<int>(), 0);
  EXPECT_FALSE(ShardPaths(config.output.dir, "val").empty());
  const inspect::VerifyResult v = inspect::VerifyDataset(config.output.dir);
  EXPECT_TRUE(v.ok()) << Problems(v);
  H5::H5File stats(config.output.dir + "/stats.h5", H5F_ACC_RDONLY);
  H5::Attribute attr = stats.openAttribute("val_groups");
  EXPECT_EQ(attr.getSpace().getSimpleExtentNpoints(), 1);
}

// output.shuffle_rows (docs/format.md): the rows of each shard are permuted by Fisher-Yates with
// splitmix64 seeded from output.seed and the shard's index (row i is row order[i] of the
// unshuffled shard), computed here independently; the values move with their rows.
TEST(CorpusShards, ShuffledShardsArePermutedAsDocumented) {
  H5::Exception::dontPrint();
  ScratchDir root;
  formats::Config config = CorpusConfig(root.path(), /*other_skeleton=*/false);
  const std::string out = config.output.dir;
  pipeline::PipelineResult plain, shuffled;
  ASSERT_TRUE(Build(config, 2, &plain).ok());
  fs::rename(out, root / "out-plain");
  config.output.shuffle_rows = true;
  ASSERT_TRUE(Build(config, 2, &shuffled).ok());
  const json m = Manifest(out);
  ASSERT_GE(m["shards"].size(), 3u);
  int index_train = 0, index_val = 0;
  for (const json& s : m["shards"]) {
    const std::string name = s["name"];
    SCOPED_TRACE(name);
    const bool val = s["split"] == "val";
    const std::uint64_t seed = config.output.seed * 1000003ULL +
                               static_cast<std::uint64_t>(val ? index_val++ : index_train++) + (val ? 500000ULL : 0ULL);
    H5::H5File a(out + "/" + name, H5F_ACC_RDONLY);
    H5::H5File b(root / ("out-plain/" + name), H5F_ACC_RDONLY);
    const std::vector<std::uint32_t> frame_a = UInt32s(a, "/frame"), frame_b = UInt32s(b, "/frame");
    const std::vector<std::uint32_t> clip_a = UInt32s(a, "/clip"), clip_b = UInt32s(b, "/clip");
    const std::vector<float> y_a = Floats(a, "/Y"), y_b = Floats(b, "/Y");
    const std::size_t n = frame_b.size();
    ASSERT_EQ(frame_a.size(), n);
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::uint64_t state = seed;
    auto splitmix = [&state] {
      std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      return z ^ (z >> 31);
    };
    for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[splitmix() % i]);
    const std::size_t y_dim = y_b.size() / n;
    std::size_t moved = 0;
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(frame_a[i], frame_b[order[i]]) << "row " << i;
      ASSERT_EQ(clip_a[i], clip_b[order[i]]) << "row " << i;
      ASSERT_TRUE(std::equal(y_a.begin() + static_cast<std::ptrdiff_t>(i * y_dim),
                             y_a.begin() + static_cast<std::ptrdiff_t>((i + 1) * y_dim),
                             y_b.begin() + static_cast<std::ptrdiff_t>(order[i] * y_dim)))
          << "row " << i;
      moved += order[i] != i ? 1 : 0;
    }
    EXPECT_GT(moved, n / 2);
  }
}

// Compression (output.compression): chunks shuffled and deflated on all threads, written with
// H5Dwrite_chunk. The shards carry the shuffle and deflate filters, hold exactly the values of an
// uncompressed build, are byte-identical on 1 and 2 threads, verify, and read in h5py.
TEST(CorpusShards, CompressedShardsEqualUncompressedOnesAndDoNotDependOnThreads) {
  H5::Exception::dontPrint();
  ScratchDir root;
  formats::Config config = CorpusConfig(root.path(), /*other_skeleton=*/false);
  const std::string out = config.output.dir;
  config.output.chunk_rows = 128;  // several chunks per shard, the last one partial
  pipeline::PipelineResult plain, gz1, gz2;
  ASSERT_TRUE(Build(config, 2, &plain).ok());
  fs::rename(out, root / "out-plain");
  config.output.compression_level = 4;
  ASSERT_TRUE(Build(config, 1, &gz1).ok());
  fs::rename(out, root / "out-gz-j1");
  ASSERT_TRUE(Build(config, 2, &gz2).ok());
  EXPECT_FALSE(gz2.shards.up_to_date);

  EXPECT_EQ(ReadAll(out + "/manifest.json"), ReadAll(root / "out-gz-j1/manifest.json"));
  const json m = Manifest(out);
  const json m_plain = Manifest(root / "out-plain");
  ASSERT_EQ(m["shards"].size(), m_plain["shards"].size());
  ASSERT_GE(m["shards"].size(), 3u);
  const inspect::VerifyResult v = inspect::VerifyDataset(out);
  EXPECT_TRUE(v.ok()) << Problems(v);
  std::uint64_t bytes_gz = 0, bytes_plain = 0;
  for (std::size_t k = 0; k < m["shards"].size(); ++k) {
    const std::string name = m["shards"][k]["name"];
    SCOPED_TRACE(name);
    EXPECT_EQ(ReadAll(out + "/" + name), ReadAll(root / ("out-gz-j1/" + name)));
    bytes_gz += m["shards"][k]["bytes"].get<std::uint64_t>();
    bytes_plain += m_plain["shards"][k]["bytes"].get<std::uint64_t>();
    H5::H5File gz(out + "/" + name, H5F_ACC_RDONLY);
    H5::H5File raw(root / ("out-plain/" + name), H5F_ACC_RDONLY);
    for (const char* set : {"/X", "/Y"}) {
      SCOPED_TRACE(set);
      EXPECT_EQ(Floats(gz, set), Floats(raw, set));
      const H5::DSetCreatPropList dcpl = gz.openDataSet(set).getCreatePlist();
      ASSERT_EQ(dcpl.getNfilters(), 2);
      unsigned flags = 0;
      std::size_t n_values = 4;
      unsigned values[4] = {};
      char filter_name[64] = {};
      unsigned config_flags = 0;
      EXPECT_EQ(dcpl.getFilter(0, flags, n_values, values, sizeof filter_name, filter_name, config_flags),
                H5Z_FILTER_SHUFFLE);
      n_values = 4;
      EXPECT_EQ(dcpl.getFilter(1, flags, n_values, values, sizeof filter_name, filter_name, config_flags),
                H5Z_FILTER_DEFLATE);
      EXPECT_EQ(values[0], 4u);  // the gzip level
      hsize_t chunk[2] = {};
      ASSERT_EQ(dcpl.getChunk(2, chunk), 2);
      EXPECT_EQ(chunk[0], 128u);
    }
  }
  EXPECT_LT(bytes_gz, bytes_plain);
  std::printf("compressed shards: %.2f MB vs %.2f MB uncompressed\n", bytes_gz / 1e6, bytes_plain / 1e6);

  // Plain h5py (Debian's python3-h5py) reads the compressed shards as the uncompressed ones.
  const std::string name = m["shards"][0]["name"];
  const std::string command =
      "/usr/bin/python3 -c \"import sys, h5py, numpy; a = h5py.File(sys.argv[1], 'r'); b = h5py.File(sys.argv[2], 'r'); "
      "sys.exit(0 if all(a[k].shape == b[k].shape and numpy.array_equal(a[k][()], b[k][()]) for k in ('X', 'Y')) "
      "and a['X'].compression == 'gzip' and a['X'].shuffle else 1)\" '" +
      out + "/" + name + "' '" + root / ("out-plain/" + name) + "'";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
}

// pipeline/dataset_files.h: the manifest's writer and its one reader agree, and the reader names
// the key of every missing or mistyped field instead of throwing.
TEST(ManifestFile, RoundTripsAndNamesTheKeyOfEveryProblem) {
  pipeline::Manifest m;
  m.version = "test";
  m.config_sha256 = std::string(64, 'a');
  m.inputs_sha256 = std::string(64, 'b');
  m.layout_name = "mcst";
  m.x_dim = 4;
  m.y_dim = 2;
  m.stats_sha256 = std::string(64, 'c');
  m.shards = {{"train-00000.h5", "train", 10, std::string(64, 'd'), 100},
              {"val-00000.h5", "val", 3, std::string(64, 'e'), 40}};
  m.train_rows = 10;
  m.val_rows = 3;
  m.train_clips = 1;
  m.val_clips = 1;
  m.total_shards = 2;
  m.bytes = 140;
  const std::string text = pipeline::ManifestText(m);
  pipeline::Manifest back;
  std::vector<std::string> problems;
  ASSERT_TRUE(pipeline::ParseManifest(text, &back, &problems));
  EXPECT_TRUE(problems.empty()) << problems.front();
  EXPECT_EQ(pipeline::ManifestText(back), text);
  EXPECT_TRUE(back.totals_read);
  EXPECT_EQ(back.shard_entries, 2);

  json j = json::parse(text);
  j["shards"][1].erase("rows");
  j["shards"][0]["bytes"] = "100";
  j["totals"]["bytes"] = "x";
  problems.clear();
  ASSERT_TRUE(pipeline::ParseManifest(j.dump(), &back, &problems));
  EXPECT_EQ(problems, (std::vector<std::string>{"shards[0]: train-00000.h5 has no byte size",
                                                "shards[1]: val-00000.h5 has no row count",
                                                "totals.bytes is not an integer"}));
  EXPECT_EQ(back.shards[0].bytes, -1);
  EXPECT_EQ(back.shards[1].rows, -1);

  for (const auto& [bad, problem] : std::vector<std::pair<std::string, std::string>>{
           {"{not json", "is not a JSON object"},
           {R"({"format": 3})", "format is 3, expected \"mocapforge-dataset\""},
           {R"({"format": "mocapforge-dataset"})", "format_version is missing, expected 1"},
           {R"({"format": "mocapforge-dataset", "format_version": 1, "shards": {}})", "layout has no integer x_dim and y_dim"}}) {
    problems.clear();
    (void)pipeline::ParseManifest(bad, &back, &problems);
    ASSERT_FALSE(problems.empty()) << bad;
    EXPECT_EQ(problems.front(), problem) << bad;
  }
  ScratchDir scratch("manifest_file");
  const Status s = pipeline::ReadManifest(scratch / "none.json", &back);
  EXPECT_EQ(s.message(), (scratch / "none.json") + ": cannot be read");
}

}  // namespace
}  // namespace mocapforge
