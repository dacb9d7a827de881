// Tests of `mocapforge stats` (inspect/dataset_stats.h, docs/stats.md): exact values on a small
// synthetic dataset written with formats::H5Writer (known mean, std, min, max; a NaN and an Inf
// counted apart; a zero-std column reported; the same figures whatever the row-block size), --raw
// as the inverse of the normalisation on the demo build (raw means equal stats.h5's means),
// --against on a dataset built with other contact thresholds, and the CLI's tables, JSON, exit
// codes and messages.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/config.h"
#include "formats/h5_file.h"
#include "inspect/dataset_stats.h"
#include "pipeline/shard_stage.h"
#include "pipeline/stages.h"
#include "tests/support/run_program.h"
#include "tests/support/temp_dir.h"

namespace mocapforge {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using inspect::DatasetStats;
using inspect::DatasetStatsOptions;

// ---- helpers ----------------------------------------------------------------------------

using ScratchDir = ::mocapforge::testing::TempDir;  // tests/support/temp_dir.h

using ::mocapforge::testing::Quote;  // tests/support/run_program.h
using ::mocapforge::testing::ReadAll;
using ::mocapforge::testing::WriteAll;

using ::mocapforge::testing::RunResult;

RunResult RunMocapforge(const std::vector<std::string>& args) {
  return ::mocapforge::testing::RunProgram(MOCAPFORGE_BINARY, args);
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

const inspect::BlockStats* FindBlock(const DatasetStats& stats, inspect::Side side, const std::string& name) {
  for (const inspect::SideStats& s : stats.sides) {
    if (s.side != side) continue;
    for (const inspect::BlockStats& b : s.blocks) {
      if (b.block.name == name) return &b;
    }
  }
  return nullptr;
}

// ---- a synthetic dataset with known answers ---------------------------------------------------

// X has 4 columns in blocks "pos" [2] (joint) and "flat" [2] (other); Y one column "out" [1].
// Stored (normalised) values per column, rows 0..5:
//   X0: 1 2 3 4 5 6         mean 3.5, population std sqrt(35/12), min 1, max 6
//   X1: -1 NaN 0 +Inf 1 0   finite -1 0 1 0: mean 0, std sqrt(0.5); 1 NaN, 1 Inf
//   X2: 7 7 7 7 7 7         zero std
//   X3: 0 0 0 0 0 10        mean 10/6
//   Y0: 0.5 x 6             zero std
// /norm: X_mean = [10, 0, -1, 2], X_std = [2, 0.5, 1, 4]; Y_mean = [3], Y_std = [0.25].
constexpr int kRows = 6;
const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();
const std::vector<std::vector<double>> kX = {
    {1, -1, 7, 0}, {2, kNan, 7, 0}, {3, 0, 7, 0}, {4, kInf, 7, 0}, {5, 1, 7, 0}, {6, 0, 7, 10}};
const std::vector<float> kXMean = {10, 0, -1, 2}, kXStd = {2, 0.5f, 1, 4};
const std::vector<float> kYMean = {3}, kYStd = {0.25f};

std::string SyntheticLayout(const std::string& name = "test") {
  json layout = {
      {"name", name}, {"x_dim", 4}, {"y_dim", 1}, {"has_phase", false},
      {"x",
       {{{"name", "pos"}, {"start", 0}, {"stop", 2}, {"shape", {2}}, {"norm", "joint"}, {"channel_groups", json::array()}, {"description", "positions"}},
        {{"name", "flat"}, {"start", 2}, {"stop", 4}, {"shape", {1, 2}}, {"norm", "other"}, {"channel_groups", json::array()}, {"description", "flat"}}}},
      {"y", {{{"name", "out"}, {"start", 0}, {"stop", 1}, {"shape", {1}}, {"norm", "other"}, {"channel_groups", json::array()}, {"description", "an output"}}}}};
  return layout.dump();
}

// Writes `dir` with train shards of `rows_per_shard` rows and a manifest. `shift` is added to
// every stored X3 value (the --against test's modified dataset).
void WriteSyntheticDataset(const std::string& dir, int rows_per_shard, double shift = 0.0,
                           const std::string& layout_name = "test") {
  fs::create_directories(dir);
  json shards = json::array();
  int shard_index = 0;
  for (int first = 0; first < kRows; first += rows_per_shard, ++shard_index) {
    const int n = std::min(rows_per_shard, kRows - first);
    std::vector<float> x, y;
    for (int r = first; r < first + n; ++r) {
      for (int c = 0; c < 4; ++c) x.push_back(static_cast<float>(kX[r][c] + (c == 3 ? shift : 0.0)));
      y.push_back(0.5f);
    }
    char name[32];
    std::snprintf(name, sizeof name, "train-%05d.h5", shard_index);
    std::unique_ptr<formats::H5Writer> w;
    ASSERT_TRUE(formats::H5Writer::Create(dir + "/" + name, &w).ok());
    const std::uint64_t xd[] = {static_cast<std::uint64_t>(n), 4}, yd[] = {static_cast<std::uint64_t>(n), 1};
    const std::uint64_t d1[] = {static_cast<std::uint64_t>(n)}, d4[] = {4}, dy[] = {1};
    formats::ChunkOptions chunks;
    chunks.rows = 2;  // several chunks per shard: exercises the row-block reads
    ASSERT_TRUE(w->WriteFloat32Chunked("/X", x, xd, chunks).ok());
    ASSERT_TRUE(w->WriteFloat32Chunked("/Y", y, yd, chunks).ok());
    std::vector<std::uint32_t> zeros32(static_cast<std::size_t>(n), 0);
    std::vector<std::uint8_t> zeros8(static_cast<std::size_t>(n), 0);
    std::vector<std::uint16_t> zeros16(static_cast<std::size_t>(n), 0);
    ASSERT_TRUE(w->WriteUInt32("/clip", zeros32, d1).ok());
    ASSERT_TRUE(w->WriteUInt32("/frame", zeros32, d1).ok());
    ASSERT_TRUE(w->WriteUInt8("/mirrored", zeros8, d1).ok());
    ASSERT_TRUE(w->WriteUInt16("/terrain", zeros16, d1).ok());
    ASSERT_TRUE(w->WriteUInt8("/gait", zeros8, d1).ok());
    ASSERT_TRUE(w->WriteFloat32("/norm/X_mean", kXMean, d4).ok());
    ASSERT_TRUE(w->WriteFloat32("/norm/X_std", kXStd, d4).ok());
    ASSERT_TRUE(w->WriteFloat32("/norm/Y_mean", kYMean, dy).ok());
    ASSERT_TRUE(w->WriteFloat32("/norm/Y_std", kYStd, dy).ok());
    ASSERT_TRUE(w->SetAttribute("/", "format", std::string("mocapforge-shard")).ok());
    const std::int32_t version[] = {1};
    ASSERT_TRUE(w->SetAttribute("/", "format_version", std::span<const std::int32_t>(version)).ok());
    ASSERT_TRUE(w->SetAttribute("/", "layout", SyntheticLayout(layout_name)).ok());
    ASSERT_TRUE(w->SetAttribute("/", "clips",
                                std::string(R"([{"id": 0, "name": "synthetic", "path": "/none.bvh", "sha256": "00",)"
                                            R"( "fps": 60.0, "frames": 6, "mirrored": false, "split": "train"}])"))
                    .ok());
    ASSERT_TRUE(w->SetAttribute("/", "config", std::string("")).ok());
    ASSERT_TRUE(w->SetAttribute("/", "version", std::string("test")).ok());
    ASSERT_TRUE(w->Commit().ok());
    shards.push_back({{"name", name}, {"split", "train"}, {"rows", n},
                      {"bytes", fs::file_size(dir + "/" + name)}, {"sha256", std::string(64, '0')}});
  }
  const json manifest = {{"format", "mocapforge-dataset"}, {"format_version", 1}, {"version", "test"},
                         {"layout", {{"name", "test"}, {"x_dim", 4}, {"y_dim", 1}}},
                         {"stats", {{"name", "stats.h5"}, {"sha256", std::string(64, '0')}}},
                         {"shards", shards},
                         {"totals", {{"train_rows", kRows}, {"val_rows", 0}, {"shards", shards.size()}}}};
  WriteAll(dir + "/manifest.json", manifest.dump(2) + "\n");
}

void ExpectSyntheticColumns(const DatasetStats& stats) {
  ASSERT_EQ(stats.sides.size(), 2u);
  const std::vector<inspect::ValueStats>& x = stats.sides[0].columns;
  ASSERT_EQ(x.size(), 4u);
  EXPECT_EQ(stats.rows, kRows);
  EXPECT_EQ(x[0].count, 6u);
  EXPECT_NEAR(x[0].mean, 3.5, 1e-12);
  EXPECT_NEAR(x[0].Std(), std::sqrt(35.0 / 12.0), 1e-12);
  EXPECT_EQ(x[0].min, 1.0);
  EXPECT_EQ(x[0].max, 6.0);
  EXPECT_EQ(x[0].nan + x[0].inf, 0u);
  EXPECT_EQ(x[1].count, 4u);
  EXPECT_EQ(x[1].nan, 1u);
  EXPECT_EQ(x[1].inf, 1u);
  EXPECT_NEAR(x[1].mean, 0.0, 1e-12);
  EXPECT_NEAR(x[1].Std(), std::sqrt(0.5), 1e-12);
  EXPECT_EQ(x[1].min, -1.0);
  EXPECT_EQ(x[1].max, 1.0);
  EXPECT_EQ(x[2].Std(), 0.0);
  EXPECT_EQ(x[2].mean, 7.0);
  EXPECT_NEAR(x[3].mean, 10.0 / 6.0, 1e-12);
  EXPECT_NEAR(x[3].Std(), std::sqrt((5 * (10.0 / 6) * (10.0 / 6) + (50.0 / 6) * (50.0 / 6)) / 6.0), 1e-12);

  const inspect::BlockStats* pos = FindBlock(stats, inspect::Side::kX, "pos");
  const inspect::BlockStats* flat = FindBlock(stats, inspect::Side::kX, "flat");
  const inspect::BlockStats* out = FindBlock(stats, inspect::Side::kY, "out");
  ASSERT_TRUE(pos && flat && out);
  // pos pools X0 (6 values) and the finite values of X1 (4): 1..6, -1, 0, 1, 0.
  EXPECT_EQ(pos->values.count, 10u);
  EXPECT_NEAR(pos->values.mean, 21.0 / 10.0, 1e-12);
  const double values[] = {1, 2, 3, 4, 5, 6, -1, 0, 1, 0};
  double m2 = 0.0;
  for (double v : values) m2 += (v - 2.1) * (v - 2.1);
  EXPECT_NEAR(pos->values.Std(), std::sqrt(m2 / 10.0), 1e-12);
  EXPECT_EQ(pos->values.min, -1.0);
  EXPECT_EQ(pos->values.max, 6.0);
  EXPECT_EQ(pos->values.nan, 1u);
  EXPECT_EQ(pos->values.inf, 1u);
  EXPECT_TRUE(pos->zero_std_columns.empty());
  EXPECT_EQ(flat->zero_std_columns, std::vector<int>({2}));
  EXPECT_EQ(out->zero_std_columns, std::vector<int>({0}));
  EXPECT_NEAR(out->values.mean, 0.5, 1e-12);
}

TEST(DatasetStatsSynthetic, ExactValuesNanInfAndZeroStd) {
  ScratchDir scratch;
  WriteSyntheticDataset(scratch / "ds", kRows);
  DatasetStats stats;
  const Status s = inspect::ComputeDatasetStats(scratch / "ds", DatasetStatsOptions{}, &stats);
  ASSERT_TRUE(s.ok()) << s.message();
  ExpectSyntheticColumns(stats);
}

TEST(DatasetStatsSynthetic, SameFiguresWhateverTheBlockRowsAndShards) {
  ScratchDir scratch;
  WriteSyntheticDataset(scratch / "one", kRows);
  WriteSyntheticDataset(scratch / "three", 2);
  for (std::uint64_t block_rows : {1u, 2u, 4u, 100u}) {
    for (const char* name : {"one", "three"}) {
      DatasetStatsOptions options;
      options.block_rows = block_rows;
      DatasetStats stats;
      ASSERT_TRUE(inspect::ComputeDatasetStats(scratch / name, options, &stats).ok());
      SCOPED_TRACE(std::string(name) + ", block_rows " + std::to_string(block_rows));
      ExpectSyntheticColumns(stats);
    }
  }
}

TEST(DatasetStatsSynthetic, RawIsStoredTimesStdPlusMean) {
  ScratchDir scratch;
  WriteSyntheticDataset(scratch / "ds", kRows);
  DatasetStatsOptions options;
  options.raw = true;
  DatasetStats stats;
  ASSERT_TRUE(inspect::ComputeDatasetStats(scratch / "ds", options, &stats).ok());
  const std::vector<inspect::ValueStats>& x = stats.sides[0].columns;
  EXPECT_NEAR(x[0].mean, 3.5 * 2 + 10, 1e-12);
  EXPECT_NEAR(x[0].Std(), std::sqrt(35.0 / 12.0) * 2, 1e-12);
  EXPECT_EQ(x[0].min, 12.0);
  EXPECT_EQ(x[0].max, 22.0);
  EXPECT_EQ(x[1].nan, 1u);  // NaN and Inf stay NaN and Inf
  EXPECT_EQ(x[1].inf, 1u);
  EXPECT_EQ(x[2].mean, 6.0);
  EXPECT_NEAR(stats.sides[1].columns[0].mean, 0.5 * 0.25 + 3, 1e-12);
}

TEST(DatasetStatsSynthetic, AgainstRanksTheShiftedBlockFirst) {
  ScratchDir scratch;
  WriteSyntheticDataset(scratch / "ref", kRows);
  WriteSyntheticDataset(scratch / "moved", kRows, /*shift=*/0.5);
  DatasetStatsOptions options;
  options.raw = true;
  DatasetStats ref, moved;
  ASSERT_TRUE(inspect::ComputeDatasetStats(scratch / "ref", options, &ref).ok());
  ASSERT_TRUE(inspect::ComputeDatasetStats(scratch / "moved", options, &moved).ok());
  const inspect::DatasetComparison c = inspect::CompareDatasetStats(ref, moved);
  ASSERT_EQ(c.blocks.size(), 3u);
  EXPECT_TRUE(c.unmatched.empty());
  EXPECT_EQ(c.blocks[0].name, "flat");
  EXPECT_EQ(c.blocks[0].max_mean_column, 3);
  // X3 raw moves by 0.5 * X_std[3] = 2; its raw reference std is 4 * std(stored X3).
  const double ref_std = ref.sides[0].columns[3].Std();
  EXPECT_NEAR(c.blocks[0].max_mean_shift, 2.0 / ref_std, 1e-9);
  EXPECT_NEAR(c.blocks[0].max_std_shift, 0.0, 1e-9);
  for (std::size_t k = 1; k < c.blocks.size(); ++k) EXPECT_EQ(c.blocks[k].score, 0.0) << c.blocks[k].name;
}

TEST(DatasetStatsSynthetic, ShardsOfAnotherLayoutOrRowCountAreErrors) {
  ScratchDir scratch;
  WriteSyntheticDataset(scratch / "ds", 3);
  WriteSyntheticDataset(scratch / "other", 3, 0.0, "other");
  fs::copy_file(scratch / "other/train-00001.h5", scratch / "ds/train-00001.h5", fs::copy_options::overwrite_existing);
  DatasetStats stats;
  Status s = inspect::ComputeDatasetStats(scratch / "ds", DatasetStatsOptions{}, &stats);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.ExitCode(), 3);
  EXPECT_EQ(s.message(), (scratch / "ds/train-00001.h5") + ": its layout attribute differs from that of " +
                             (scratch / "ds/train-00000.h5") + " (shards of two builds?)");
  // A shard with other rows than the manifest says is caught by the shape check.
  WriteSyntheticDataset(scratch / "ds", 3);
  json m = json::parse(ReadAll(scratch / "ds/manifest.json"));
  m["shards"][1]["rows"] = 2;
  WriteAll(scratch / "ds/manifest.json", m.dump());
  s = inspect::ComputeDatasetStats(scratch / "ds", DatasetStatsOptions{}, &stats);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.ExitCode(), 3);
  EXPECT_NE(s.message().find("train-00001.h5: /X has shape [3,4], expected [2,4]"), std::string::npos) << s.message();
}

// ---- the demo build --------------------------------------------------------------------------

// Builds the demo (samples/demo.toml as it is) and two flat-ground builds of the same capture
// that differ only in their contact thresholds (the figures of the CLI tests are those of flat
// ground, whatever the demo's terrain settings).
class StatsDemo : public ::testing::Test {
 protected:
  static void Build(formats::Config config, std::string* out) {
    pipeline::RunOptions options;
    options.quiet = true;
    pipeline::PipelineResult result;
    const Status s = pipeline::RunPipeline(config, options, pipeline::Stage::kShards, {}, &result);
    ASSERT_TRUE(s.ok()) << s.message();
    *out = config.output.dir;
  }
  static formats::Config FlatConfig(const std::string& name, double velocity_mps, double height_m) {
    const std::string samples = MOCAPFORGE_SAMPLES_DIR;
    const std::string text = "[input]\nfiles = [\"" + samples + "/cmu/*.bvh\"]\nprofile = \"" + samples +
                             "/profiles/cmu31.toml\"\nmirror = true\n[labels]\ncontact_velocity = " +
                             std::to_string(velocity_mps) + "\ncontact_height = " + std::to_string(height_m) +
                             "\n[terrain]\nmode = \"flat\"\n[output]\ndir = \"out/" + name +
                             "\"\nwork = \"work/" + name + "\"\n";
    formats::Config config;
    const Status s = formats::LoadConfig(text, name + ".toml", &config, scratch_->path());
    EXPECT_TRUE(s.ok()) << s.message();
    return config;
  }
  static void SetUpTestSuite() {
    scratch_ = new ScratchDir;
    fs::copy(MOCAPFORGE_SAMPLES_DIR, *scratch_ / "samples", fs::copy_options::recursive);
    formats::Config config;
    ASSERT_TRUE(formats::LoadConfigFile(*scratch_ / "samples/demo.toml", &config).ok());
    Build(config, &demo_);
    Build(FlatConfig("flat", 0.15, 0.05), &flat_);
    // Much looser heel thresholds: more frames in contact.
    Build(FlatConfig("loose", 0.6, 0.15), &loose_);
  }
  static void TearDownTestSuite() { delete scratch_; }

  inline static ScratchDir* scratch_ = nullptr;
  inline static std::string demo_, flat_, loose_;
};

TEST_F(StatsDemo, RawMeansEqualStatsH5Means) {
  for (const std::string& dir : {demo_, flat_}) {
    SCOPED_TRACE(dir);
    DatasetStatsOptions options;
    options.raw = true;
    DatasetStats stats;
    const Status s = inspect::ComputeDatasetStats(dir, options, &stats);
    ASSERT_TRUE(s.ok()) << s.message();
    pipeline::StatsFile file;
    ASSERT_TRUE(pipeline::ReadStatsFile(dir + "/stats.h5", &file).ok());
    ASSERT_EQ(static_cast<std::uint64_t>(stats.rows), file.x.count);
    const std::vector<double> x_std = file.x.Std(), y_std = file.y.Std();
    for (int side = 0; side < 2; ++side) {
      const features::ColumnStats& ref = side == 0 ? file.x : file.y;
      const std::vector<double>& ref_std = side == 0 ? x_std : y_std;
      const std::vector<inspect::ValueStats>& cols = stats.sides[static_cast<std::size_t>(side)].columns;
      ASSERT_EQ(cols.size(), ref.mean.size());
      int worst = 0;
      double worst_error = 0.0;
      for (std::size_t c = 0; c < cols.size(); ++c) {
        ASSERT_EQ(cols[c].count, ref.count);
        const double error = std::fabs(cols[c].mean - ref.mean[c]) / std::max(1.0, std::fabs(ref.mean[c]));
        if (error > worst_error) {
          worst_error = error;
          worst = static_cast<int>(c);
        }
        EXPECT_NEAR(cols[c].Std(), ref_std[c], 1e-5 * std::max(1.0, ref_std[c])) << "side " << side << " column " << c;
      }
      EXPECT_LT(worst_error, 1e-6) << "side " << side << " column " << worst;
    }
  }
}

TEST_F(StatsDemo, NormalisedTrainColumnsHaveMeanZero) {
  for (const std::string& dir : {demo_, flat_}) {
    SCOPED_TRACE(dir);
    DatasetStats stats;
    ASSERT_TRUE(inspect::ComputeDatasetStats(dir, DatasetStatsOptions{}, &stats).ok());
    for (const inspect::SideStats& side : stats.sides) {
      for (const inspect::ValueStats& c : side.columns) EXPECT_NEAR(c.mean, 0.0, 1e-4);
    }
    // The joint blocks' mean column std is the joint weight (0.1), by construction of block_mean.
    const inspect::BlockStats* fine = FindBlock(stats, inspect::Side::kX, "fine_past");
    ASSERT_NE(fine, nullptr);
    EXPECT_NEAR(fine->mean_column_std, 0.1, 1e-4);
  }
  // Flat ground: the trajectory heights are the zero-std columns, as stats.h5 says.
  DatasetStats stats;
  ASSERT_TRUE(inspect::ComputeDatasetStats(flat_, DatasetStatsOptions{}, &stats).ok());
  pipeline::StatsFile file;
  ASSERT_TRUE(pipeline::ReadStatsFile(flat_ + "/stats.h5", &file).ok());
  const inspect::BlockStats* heights = FindBlock(stats, inspect::Side::kX, "trajectory_heights");
  ASSERT_NE(heights, nullptr);
  EXPECT_EQ(heights->zero_std_columns, file.norm_x.zero_std_columns);
}

TEST_F(StatsDemo, AgainstLooserContactsMovesTheContactsMost) {
  DatasetStatsOptions options;
  options.raw = true;
  DatasetStats ref, loose;
  ASSERT_TRUE(inspect::ComputeDatasetStats(flat_, options, &ref).ok());
  ASSERT_TRUE(inspect::ComputeDatasetStats(loose_, options, &loose).ok());
  const inspect::DatasetComparison c = inspect::CompareDatasetStats(ref, loose);
  ASSERT_FALSE(c.blocks.empty());
  EXPECT_EQ(c.blocks.front().side, inspect::Side::kY);
  EXPECT_EQ(c.blocks.front().name, "contacts");
  EXPECT_GT(c.blocks.front().mean_shift, 0.05);  // more frames in contact
  for (std::size_t k = 1; k < c.blocks.size(); ++k) EXPECT_LE(c.blocks[k].score, c.blocks[k - 1].score);

  const RunResult r = RunMocapforge({"stats", loose_, "--against", flat_});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> lines = Lines(r.out);
  std::size_t header = 0;
  while (header < lines.size() && lines[header].rfind("moved most against", 0) != 0) ++header;
  ASSERT_LT(header + 2, lines.size()) << r.out;
  EXPECT_EQ(lines[header + 2].rfind("Y/contacts ", 0), 0u) << r.out;
}

// ---- the command line ----------------------------------------------------------------------------

TEST_F(StatsDemo, CliTablesFitOneHundredColumns) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"stats", flat_}, {"stats", demo_, "--raw", "--columns"}, {"stats", flat_, "--against", loose_}}) {
    const RunResult r = RunMocapforge(args);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    for (const std::string& line : Lines(r.out)) {
      if (line.rfind("stats of ", 0) == 0 || line.rfind("moved most against", 0) == 0 ||
          line.rfind("zero-std ", 0) == 0) {
        continue;  // these name paths, which can be of any length
      }
      EXPECT_LE(line.size(), 100u) << line;
    }
    for (const char* block : {"fine_past", "coarse_past", "trajectory_positions", "trajectory_directions",
                              "trajectory_heights", "trajectory_gaits", "root_velocity", "contacts",
                              "future_positions", "future_directions", "pose"}) {
      EXPECT_NE(r.out.find(std::string("\n") + block + " "), std::string::npos) << block;
    }
  }
  const RunResult columns = RunMocapforge({"stats", flat_, "--columns"});
  EXPECT_NE(columns.out.find("fine_past[4,30,5]"), std::string::npos);
  EXPECT_NE(columns.out.find("102 zero-std X columns (std < 1e-06): 0, 2, 6,"), std::string::npos) << columns.out;
  EXPECT_NE(columns.out.find(" 1338-1373,"), std::string::npos) << columns.out;
}

TEST_F(StatsDemo, CliJsonSchema) {
  const RunResult r = RunMocapforge({"stats", flat_, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out.substr(0, 400);
  EXPECT_EQ(j["format"], "mocapforge-dataset-stats");
  EXPECT_EQ(j["format_version"], 1);
  EXPECT_EQ(j["split"], "train");
  EXPECT_EQ(j["values"], "normalised");
  EXPECT_EQ(j["rows"], 978);
  EXPECT_EQ(j["layout"]["name"], "mcst");
  EXPECT_EQ(j["x"]["columns"], 1434);
  EXPECT_EQ(j["y"]["columns"], 310);
  EXPECT_FALSE(j.contains("p"));
  EXPECT_FALSE(j.contains("against"));
  ASSERT_EQ(j["x"]["blocks"].size(), 6u);
  for (const json& b : j["x"]["blocks"]) {
    for (const char* key : {"name", "start", "stop", "shape", "norm", "count", "mean", "std", "min", "max", "nan",
                            "inf", "mean_column_std", "zero_std_columns"}) {
      EXPECT_TRUE(b.contains(key)) << key;
    }
  }
  for (const char* key : {"count", "mean", "std", "min", "max", "nan", "inf"}) {
    EXPECT_EQ(j["x"]["column_stats"][key].size(), 1434u) << key;
  }
  // The constant columns of flat ground: the hips' own x and z in their root frame, the trajectory's
  // sample 6 (frame i itself), and every terrain height.
  const std::vector<int> zero = j["x"]["zero_std_columns"].get<std::vector<int>>();
  EXPECT_EQ(zero.front(), 0);
  for (int c = 1338; c < 1374; ++c) EXPECT_NE(std::find(zero.begin(), zero.end(), c), zero.end()) << c;

  const RunResult against = RunMocapforge({"stats", loose_, "--json", "--raw", "--against", flat_});
  ASSERT_EQ(against.exit_code, 0) << against.err;
  const json a = json::parse(against.out, nullptr, false);
  ASSERT_TRUE(a.contains("against"));
  EXPECT_EQ(a["values"], "raw");
  EXPECT_EQ(a["against"]["values"], "raw");
  EXPECT_EQ(a["against"]["blocks"][0]["side"], "y");
  EXPECT_EQ(a["against"]["blocks"][0]["name"], "contacts");
}

TEST(StatsCli, ExitCodesAndMessages) {
  ScratchDir scratch;
  // A directory that does not exist: 3, naming it.
  RunResult r = RunMocapforge({"stats", scratch / "missing"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "mocapforge: error: " + (scratch / "missing") +
                       ": no such directory (expected a dataset directory, output.dir of a build)\n");
  // A file, not a directory.
  WriteAll(scratch / "file", "x");
  r = RunMocapforge({"stats", scratch / "file"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find(": not a directory"), std::string::npos) << r.err;
  // A directory without a manifest (an interrupted build, or not a dataset).
  fs::create_directories(scratch / "empty");
  r = RunMocapforge({"stats", scratch / "empty"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err, "mocapforge: error: " + (scratch / "empty") +
                       "/manifest.json: missing: the dataset is incomplete (a build was interrupted or failed) or "
                       "this is not a dataset directory\n");
  // A manifest that is not JSON.
  fs::create_directories(scratch / "bad");
  WriteAll(scratch / "bad/manifest.json", "{not json");
  r = RunMocapforge({"stats", scratch / "bad"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("manifest.json: is not a JSON object"), std::string::npos) << r.err;
  // The synthetic dataset has no val split.
  WriteSyntheticDataset(scratch / "ds", kRows);
  r = RunMocapforge({"stats", scratch / "ds", "--split", "val"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("the val split has no rows (6 train rows, 0 val rows; choose another with --split)"),
            std::string::npos)
      << r.err;
  r = RunMocapforge({"stats", scratch / "ds", "--split", "all"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("all split, 1 shard, 6 rows"), std::string::npos) << r.out;
  // A bad --against directory: 3.
  r = RunMocapforge({"stats", scratch / "ds", "--against", scratch / "missing"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("missing: no such directory"), std::string::npos) << r.err;
  // Usage errors: 2.
  EXPECT_EQ(RunMocapforge({"stats"}).exit_code, 2);
  r = RunMocapforge({"stats", scratch / "ds", "--split", "test"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "mocapforge: error: --split: expected train, val or all, got 'test'\n");
  EXPECT_EQ(RunMocapforge({"stats", scratch / "ds", "--bogus"}).exit_code, 2);
  EXPECT_EQ(RunMocapforge({"stats", "--help"}).exit_code, 0);
}

TEST(StatsCli, SyntheticTableShowsNanInfAndZeroStd) {
  ScratchDir scratch;
  WriteSyntheticDataset(scratch / "ds", kRows);
  const RunResult r = RunMocapforge({"stats", scratch / "ds"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // block, shape, mean, std, min, max, nan, inf, zero-std
  EXPECT_NE(r.out.find("\npos                    2                2.1      2.211         -1          6      1      1        0\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("1 zero-std X column (std < 1e-06): 2\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 zero-std Y column (std < 1e-06): 0\n"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace mocapforge
