// The terrain stage (pipeline/terrain_stage.h) end to end on the sample excerpt of CMU 01_01
// (a flat-floor capture, forward jumps): flat mode gives one plane per clip at the mean
// foot-down height; fit mode (flat shortcut off) gives k variants per segment over procedural
// terrain, corrected so the feet touch it (residual under 1 cm, no free foot deeper than 2 cm
// below it), with the report fields of the terrain issue; the feature stage then holds one
// copy of the rows per variant; results do not depend on the thread count; a rerun does
// nothing; `terrain generate` is deterministic for a seed.
#include "pipeline/terrain_stage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "features/rows.h"
#include "formats/config.h"
#include "formats/file_io.h"
#include "pipeline/clip_files.h"
#include "pipeline/features_stage.h"
#include "pipeline/stages.h"
#include "tests/support/temp_dir.h"

namespace mocapforge::pipeline {
namespace {
namespace fs = std::filesystem;
using testing::TempDir;

const std::string kExcerpt = std::string(MOCAPFORGE_SAMPLES_DIR) + "/cmu/01_01_excerpt.bvh";
const std::string kProfile = std::string(MOCAPFORGE_SAMPLES_DIR) + "/profiles/cmu31.toml";

std::string WriteConfig(const TempDir& dir, const std::string& terrain, const std::string& name = "config.toml") {
  const std::string path = dir / name;
  std::ofstream(path) << "[input]\nfiles = [\"" << kExcerpt << "\"]\nprofile = \"" << kProfile
                      << "\"\nmirror = true\n[terrain]\n"
                      << terrain << "\n[output]\nwork = \"work\"\ndir = \"out\"\n";
  return path;
}

formats::Config Load(const std::string& path) {
  formats::Config config;
  const Status s = formats::LoadConfigFile(path, &config);
  EXPECT_TRUE(s.ok()) << s.message();
  return config;
}

PipelineResult RunStages(const formats::Config& config, Stage last, int threads = 2, bool force = false) {
  RunOptions options;
  options.quiet = true;
  options.threads = threads;
  options.force = force;
  PipelineResult result;
  const Status s = RunPipeline(config, options, last, {}, &result);
  EXPECT_TRUE(s.ok()) << s.message();
  return result;
}

ClipTerrain ReadTerrain(const formats::Config& config, const std::string& id) {
  ClipTerrain t;
  const Status s = ReadClipTerrain(TerrainPath(config.output.work, id), &t);
  EXPECT_TRUE(s.ok()) << s.message();
  return t;
}

nlohmann::json Report(const formats::Config& config) {
  std::string text;
  EXPECT_TRUE(formats::ReadFileInto(config.output.work + "/report.json", &text).ok());
  return nlohmann::json::parse(text);
}

// Row ranges in order, disjoint, covering exactly RowRange; windows inside the clip and
// around their rows by the +-1 s the trajectories reach.
void ExpectSegmentsCover(const ClipTerrain& t, const formats::Config& config, double fps) {
  int first = 0, last = -1;
  features::RowRange(t.frames, fps, RowOptionsFor(config), &first, &last);
  ASSERT_FALSE(t.segments.empty());
  EXPECT_EQ(t.segments.front().row_begin, first);
  EXPECT_EQ(t.segments.back().row_end, last + 1);
  EXPECT_EQ(t.segments.front().window_begin, 0);
  EXPECT_EQ(t.segments.back().window_end, t.frames);
  for (std::size_t s = 0; s < t.segments.size(); ++s) {
    const ClipTerrain::Segment& g = t.segments[s];
    EXPECT_LT(g.row_begin, g.row_end);
    if (s > 0) {
      EXPECT_EQ(g.row_begin, t.segments[s - 1].row_end);
    }
    EXPECT_LE(g.window_begin, std::max(0, g.row_begin - 60));
    EXPECT_GE(g.window_end, std::min(t.frames, g.row_end + 60));
  }
}

TEST(TerrainStage, FlatModeIsOnePlanePerClip) {
  TempDir dir("terrain");
  const formats::Config config = Load(WriteConfig(dir, "mode = \"flat\""));
  const PipelineResult r = RunStages(config, Stage::kTerrain);
  ASSERT_EQ(r.terrain.clips.size(), 2u);
  for (const TerrainedClip& c : r.terrain.clips) {
    ASSERT_TRUE(c.ok) << c.reason;
    EXPECT_EQ(c.variants, 1);
    EXPECT_EQ(c.segments, 1);
    EXPECT_EQ(c.flat_segments, 1);
    EXPECT_EQ(c.rays, 0);
    const ClipTerrain t = ReadTerrain(config, c.id);
    EXPECT_EQ(t.mode, "flat");
    ExpectSegmentsCover(t, config, 60.0);
    ASSERT_EQ(t.variant_info.size(), 1u);
    const double plane = t.variant_info[0][0].offset_y;
    EXPECT_EQ(t.variant_info[0][0].source, -1);
    for (double h : t.root_heights) ASSERT_EQ(h, plane);
    for (double h : t.feet_heights) ASSERT_EQ(h, plane);
    for (float h : t.map_heights) ASSERT_EQ(h, static_cast<float>(plane));
    // Planted soles rest on the clip's floor (its lowest foot points).
    CanonicalClip clip;
    ASSERT_TRUE(ReadClip(ClipPath(config.output.work, c.id), &clip).ok());
    EXPECT_NEAR(plane, features::FlatFloorHeight(clip.global, clip.skeleton, clip.profile), 0.01);
    // On a plane, the residual is the spread of the foot-down heights, uncorrected.
    EXPECT_EQ(c.contact_residual_max_m, c.contact_residual_before_max_m);
    EXPECT_LT(c.contact_residual_max_m, 0.03);
  }
}

TEST(TerrainStage, FitGivesCorrectedVariantsAndTheReportFields) {
  TempDir dir("terrain");
  const formats::Config config =
      Load(WriteConfig(dir, "mode = \"fit\"\nvariants = 4\npatch_count = 1500\nflat_threshold_m = 0.0\ngenerated = 2"));
  const PipelineResult r = RunStages(config, Stage::kFeatures);
  ASSERT_EQ(r.terrain.clips.size(), 2u);
  EXPECT_EQ(r.terrain.sources, 2);  // hills and slopes: no two patches alike
  EXPECT_EQ(r.terrain.placements, 1500);
  const nlohmann::json report = Report(config);
  std::map<std::string, nlohmann::json> by_id;
  for (const auto& c : report["clips"]) by_id[c["id"].get<std::string>()] = c;
  for (const TerrainedClip& c : r.terrain.clips) {
    ASSERT_TRUE(c.ok) << c.reason;
    EXPECT_EQ(c.variants, 4);
    EXPECT_EQ(c.flat_segments, 0);
    EXPECT_GE(c.segments, 3);  // 10 s of jumps, at most 3 s a segment
    EXPECT_GT(c.rays, 0);
    EXPECT_LT(c.contact_residual_max_m, 0.01);
    EXPECT_LT(c.contact_residual_max_m, c.contact_residual_before_max_m);
    EXPECT_LT(c.penetration_max_m, 0.02);
    const nlohmann::json& t = by_id.at(c.id)["terrain"];
    for (const char* key : {"variants", "contact_residual_max_m", "contact_residual_before_max_m",
                            "penetration_max_m", "ray_retries"}) {
      EXPECT_TRUE(t.contains(key)) << key;
    }
    EXPECT_EQ(t["variants"], 4);
    EXPECT_DOUBLE_EQ(t["contact_residual_max_m"].get<double>(), c.contact_residual_max_m);

    const ClipTerrain terrain = ReadTerrain(config, c.id);
    EXPECT_EQ(terrain.mode, "fit");
    EXPECT_EQ(terrain.source_names.size(), 2u);
    ExpectSegmentsCover(terrain, config, 60.0);
    for (std::size_t s = 0; s < terrain.segments.size(); ++s) {
      ASSERT_EQ(terrain.segments[s].variants, 4);
      std::set<std::tuple<int, double, double, double>> placements;
      for (const ClipTerrain::VariantInfo& v : terrain.variant_info[s]) {
        EXPECT_GE(v.source, 0);
        EXPECT_LT(v.contact_error_m, 0.01);
        placements.insert({v.source, v.x, v.z, v.yaw});
      }
      EXPECT_EQ(placements.size(), 4u) << "variants are distinct patches";
      // Best first.
      for (std::size_t v = 1; v < terrain.variant_info[s].size(); ++v) {
        EXPECT_LE(terrain.variant_info[s][v - 1].score, terrain.variant_info[s][v].score);
      }
    }
    for (double h : terrain.root_heights) ASSERT_TRUE(std::isfinite(h));
    for (double h : terrain.window_heights[0]) ASSERT_TRUE(std::isfinite(h));

    // One copy of the rows per variant, each segment's rows against its own terrain.
    ClipRows rows;
    ASSERT_TRUE(ReadClipRows(FeaturesPath(config.output.work, c.id), &rows).ok());
    int first = 0, last = -1;
    features::RowRange(terrain.frames, 60.0, RowOptionsFor(config), &first, &last);
    const int per_variant = last - first + 1;
    EXPECT_EQ(rows.count, 4 * per_variant);
    std::map<int, int> per_terrain;
    for (std::uint16_t v : rows.terrain) ++per_terrain[v];
    EXPECT_EQ(per_terrain.size(), 4u);
    for (const auto& [v, n] : per_terrain) EXPECT_EQ(n, per_variant) << "variant " << v;
    for (float x : rows.x) ASSERT_TRUE(std::isfinite(x));
    // Variants are copies of the same frames over different terrain: each copy's first row
    // is frame `first`, and its heights differ from variant 0's.
    for (int v = 1; v < 4; ++v) {
      const std::size_t row = static_cast<std::size_t>(v * per_variant);
      EXPECT_EQ(rows.frame[row], static_cast<std::uint32_t>(first));
      bool differs = false;
      for (std::size_t k = 0; k < static_cast<std::size_t>(rows.x_dim); ++k) {
        differs = differs || rows.x[k] != rows.x[row * static_cast<std::size_t>(rows.x_dim) + k];
      }
      EXPECT_TRUE(differs) << "variant " << v;
    }
  }
}

TEST(TerrainStage, AutomaticFlatOnAFlatFloorAndRerunIsUpToDate) {
  TempDir dir("terrain");
  const formats::Config config = Load(WriteConfig(dir, "mode = \"fit\"\npatch_count = 500\ngenerated = 1"));
  const PipelineResult r = RunStages(config, Stage::kTerrain);
  for (const TerrainedClip& c : r.terrain.clips) {
    ASSERT_TRUE(c.ok) << c.reason;
    // The capture's floor is flat: every segment's foot-down heights span less than 5 cm.
    EXPECT_EQ(c.flat_segments, c.segments);
    EXPECT_EQ(c.variants, 1);
  }
  const PipelineResult again = RunStages(config, Stage::kTerrain);
  EXPECT_EQ(again.terrain.up_to_date, 2);
  EXPECT_EQ(again.terrain.written, 0);
  EXPECT_EQ(again.terrain.setup_seconds, 0.0) << "sources are not loaded when nothing is redone";
}

TEST(TerrainStage, SameTerrainWithOneAndTwoThreads) {
  TempDir a("terrain"), b("terrain");
  const std::string terrain = "mode = \"fit\"\nvariants = 3\npatch_count = 800\nflat_threshold_m = 0.0\ngenerated = 2";
  const formats::Config ca = Load(WriteConfig(a, terrain));
  const formats::Config cb = Load(WriteConfig(b, terrain));
  RunStages(ca, Stage::kTerrain, 1);
  RunStages(cb, Stage::kTerrain, 2);
  for (const std::string id : {"01_01_excerpt", "01_01_excerpt~mirror"}) {
    const ClipTerrain ta = ReadTerrain(ca, id), tb = ReadTerrain(cb, id);
    EXPECT_EQ(ta.window_heights, tb.window_heights) << id;
    EXPECT_EQ(ta.root_heights, tb.root_heights) << id;
    EXPECT_EQ(ta.map_heights.size(), tb.map_heights.size());
    for (std::size_t i = 0; i < ta.map_heights.size(); ++i) {
      ASSERT_TRUE(ta.map_heights[i] == tb.map_heights[i] || (std::isnan(ta.map_heights[i]) && std::isnan(tb.map_heights[i])));
    }
  }
}

TEST(TerrainStage, MissingSourcesAreAConfigError) {
  TempDir dir("terrain");
  const formats::Config config =
      Load(WriteConfig(dir, "mode = \"fit\"\nsources = [\"" + dir.path() + "/nothing/*.txt\"]"));
  RunOptions options;
  options.quiet = true;
  PipelineResult result;
  const Status s = RunPipeline(config, options, Stage::kTerrain, {}, &result);
  EXPECT_EQ(s.kind(), ErrorKind::kConfig);
  EXPECT_NE(s.message().find("no file matches"), std::string::npos) << s.message();
}

TEST(TerrainStage, FitsUserHeightmapsFromTheConfig) {
  TempDir dir("terrain");
  // A gentle slope along x as a PFNN text grid, 0.2 m cells, heights in centimetres.
  {
    std::ofstream map(dir / "slope.txt");
    for (int z = 0; z <= 100; ++z) {
      for (int x = 0; x <= 100; ++x) map << (x * 2) << (x < 100 ? " " : "\n");
    }
  }
  const formats::Config config = Load(WriteConfig(
      dir, "mode = \"fit\"\nvariants = 2\npatch_count = 300\nflat_threshold_m = 0.0\ncell_m = 0.2\nheight_scale = 0.01\n"
           "sources = [\"" + dir.path() + "/*.txt\"]"));
  const PipelineResult r = RunStages(config, Stage::kTerrain);
  EXPECT_EQ(r.terrain.sources, 1);
  for (const TerrainedClip& c : r.terrain.clips) {
    ASSERT_TRUE(c.ok) << c.reason;
    EXPECT_EQ(c.variants, 2);
    EXPECT_LT(c.contact_residual_max_m, 0.01);
    const ClipTerrain t = ReadTerrain(config, c.id);
    ASSERT_EQ(t.source_names.size(), 1u);
    EXPECT_EQ(fs::path(t.source_names[0]).filename(), "slope.txt");
  }
}

// More variants than the fitter's default 192 pruning candidates (a valid config: variants may
// go up to patch_count): every clip gets them all, not the internal "coarse_keep must be >= k".
TEST(TerrainStage, MoreVariantsThanThePruningKeepsAreFitted) {
  TempDir dir("terrain");
  const formats::Config config = Load(WriteConfig(
      dir, "mode = \"fit\"\nvariants = 200\npatch_count = 400\nflat_threshold_m = 0.0\n"));
  const PipelineResult r = RunStages(config, Stage::kTerrain);
  ASSERT_FALSE(r.terrain.clips.empty());
  for (const TerrainedClip& c : r.terrain.clips) {
    ASSERT_TRUE(c.ok) << c.reason;
    EXPECT_EQ(c.variants, 200);
  }
}

TEST(TerrainGenerate, DeterministicForASeed) {
  TempDir dir("terrain");
  auto run = [&](const std::string& out, int seed) {
    const std::string cmd = std::string(MOCAPFORGE_BINARY) + " terrain generate -o " + out + " --seed " +
                            std::to_string(seed) + " --count 7 --cells 32 > " + out + ".list 2>/dev/null";
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(run(dir / "a", 5), 0);
  ASSERT_EQ(run(dir / "b", 5), 0);
  ASSERT_EQ(run(dir / "c", 6), 0);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir / "a")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  ASSERT_EQ(names.size(), 7u);
  EXPECT_EQ(names[0], "map_000_hills.txt");
  EXPECT_EQ(names[6], "map_006_hills.txt");
  int differ = 0;
  for (const std::string& n : names) {
    std::string a, b, c;
    ASSERT_TRUE(formats::ReadFileInto(dir / ("a/" + n), &a).ok());
    ASSERT_TRUE(formats::ReadFileInto(dir / ("b/" + n), &b).ok());
    ASSERT_TRUE(formats::ReadFileInto(dir / ("c/" + n), &c).ok());
    EXPECT_EQ(a, b) << n;
    differ += a != c ? 1 : 0;
    // 33 rows of 33 heights.
    std::istringstream in(a);
    std::string line;
    int rows = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream values(line);
      int count = 0;
      for (double v; values >> v;) ++count;
      EXPECT_EQ(count, 33);
      ++rows;
    }
    EXPECT_EQ(rows, 33) << n;
  }
  EXPECT_EQ(differ, 7);
  const std::string bad = std::string(MOCAPFORGE_BINARY) + " terrain generate -o " + (dir / "d") + " --count 0 2>/dev/null";
  EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 2);
}

}  // namespace
}  // namespace mocapforge::pipeline
