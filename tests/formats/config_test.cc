// Tests of the config loader: defaults, every key, every error kind with its exact message and
// position, several errors at once, path resolution, ToToml round trips, Config::Check().
#include "formats/config.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace mocapforge::formats {
namespace {

namespace fs = std::filesystem;

// A minimal valid config.
constexpr const char* kMinimal = "[input]\nfiles = [\"a.bvh\"]\n";

Status Load(const std::string& text, Config* out) { return LoadConfig(text, "cfg.toml", out); }

std::string LoadError(const std::string& text) {
  Config c;
  const Status status = Load(text, &c);
  EXPECT_FALSE(status.ok()) << text;
  EXPECT_EQ(status.kind(), ErrorKind::kConfig);
  return status.message();
}

// A full config where every key differs from its default.
constexpr const char* kFull = R"([input]
files = ["captures/*.bvh", "more/**/*.bvh"]
profile = "profiles/cmu31.toml"
scale = 0.056444
up = "z"
fps = 30
mirror = true

[labels]
contact_velocity = 0.2
contact_height = 0.07
contact_velocity_toe = 0.25
contact_height_toe = 0.04
hysteresis = 1.5
min_contact_s = 0.1
min_gap_s = 0.2
gait = "walk"

[labels.gait_overrides]
"run_*.bvh" = "jog"
"captures/crouch/*.bvh" = "crouch"

[terrain]
mode = "fit"
sources = ["maps/hills.txt", "maps/steps.obj"]
variants = 4
patch_count = 500
patch_size_m = 3.5
seed = 7
flat_threshold_m = 0.02

[features]
layout = "pfnn"
past_frames = [2, 4, 8]
rotation = "6d"
past_relative_to = "current"

[stats]
std_mode = "per_dim"
joint_weight = 0.2
other_weight = 0.5
min_std = 1e-5

[stats.blocks.trajectory]
std_mode = "block_mean"
weight = 2.0

[stats.blocks.fine_past]
weight = 0.3

[output]
dir = "dataset"
work = "cache"
shard_rows = 5000
chunk_rows = 256
compression = 6
shuffle_rows = true
val_fraction = 0.25
seed = 42
)";

TEST(ConfigTest, DefaultsOfTheStruct) {
  const Config c;
  EXPECT_TRUE(c.input.files.empty());
  EXPECT_EQ(c.input.profile, "auto");
  EXPECT_FALSE(c.input.scale.has_value());
  EXPECT_EQ(c.input.up, UpAxis::kY);
  EXPECT_EQ(c.input.fps, 60.0);
  EXPECT_FALSE(c.input.mirror);
  // Contact speeds measured on the real corpus (docs/labels.md): the heel (ankle) joint swings
  // about the heel while it is down, the toe joint rolls at push-off; they have their own values.
  EXPECT_EQ(c.labels.contact_velocity_mps, 0.8);
  EXPECT_EQ(c.labels.contact_height_m, 0.05);
  EXPECT_EQ(c.labels.contact_velocity_toe_mps, 0.6);
  EXPECT_FALSE(c.labels.contact_height_toe_m.has_value());
  EXPECT_EQ(c.labels.toe_velocity_mps(), 0.6);
  EXPECT_EQ(c.labels.toe_height_m(), 0.05);
  EXPECT_EQ(c.labels.hysteresis, 1.25);
  EXPECT_EQ(c.labels.min_contact_s, 0.05);
  EXPECT_EQ(c.labels.min_gap_s, 0.05);
  EXPECT_FALSE(c.labels.gait.has_value());
  EXPECT_TRUE(c.labels.gait_overrides.empty());
  EXPECT_EQ(c.terrain.mode, TerrainMode::kFlat);
  EXPECT_TRUE(c.terrain.sources.empty());
  EXPECT_EQ(c.terrain.variants, 10);
  EXPECT_EQ(c.terrain.patch_count, 20000);
  EXPECT_EQ(c.terrain.patch_size_m, 5.0);
  EXPECT_EQ(c.terrain.seed, 1u);
  EXPECT_EQ(c.terrain.flat_threshold_m, 0.05);
  EXPECT_EQ(c.features.layout, Layout::kMcst);
  EXPECT_EQ(c.features.past_frames, (std::vector<int>{1, 10, 20, 30, 40}));
  EXPECT_EQ(c.features.rotation, RotationEncoding::kLog);
  EXPECT_EQ(c.features.past_relative_to, PastFrame::kOwn);
  EXPECT_EQ(c.stats.std_mode, StdMode::kBlockMean);
  EXPECT_EQ(c.stats.joint_weight, 0.1);
  EXPECT_EQ(c.stats.other_weight, 1.0);
  EXPECT_EQ(c.stats.min_std, 1e-6);
  EXPECT_TRUE(c.stats.blocks.empty());
  EXPECT_EQ(c.output.dir, "out");
  EXPECT_EQ(c.output.work, "work");
  EXPECT_EQ(c.output.shard_rows, 100000);
  EXPECT_EQ(c.output.chunk_rows, 0);  // auto: about 1 MiB per chunk
  EXPECT_EQ(c.output.compression_level, 0);
  EXPECT_FALSE(c.output.shuffle_rows);
  EXPECT_EQ(c.output.val_fraction, 0.1);
  EXPECT_EQ(c.output.seed, 1u);
  EXPECT_TRUE(c.config_dir.empty());
}

TEST(ConfigTest, MinimalConfigGetsEveryDefault) {
  Config c;
  ASSERT_TRUE(Load(kMinimal, &c).ok());
  Config expected;
  expected.input.files = {"a.bvh"};
  EXPECT_EQ(c, expected);
  EXPECT_TRUE(c.Check().ok());
}

TEST(ConfigTest, ASingleGlobStringIsAListOfOne) {
  Config c;
  ASSERT_TRUE(Load("[input]\nfiles = \"x/*.bvh\"\n", &c).ok());
  EXPECT_EQ(c.input.files, std::vector<std::string>{"x/*.bvh"});
}

TEST(ConfigTest, EveryKeyIsParsed) {
  Config c;
  const Status status = Load(kFull, &c);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(c.input.files, (std::vector<std::string>{"captures/*.bvh", "more/**/*.bvh"}));
  EXPECT_EQ(c.input.profile, "profiles/cmu31.toml");
  ASSERT_TRUE(c.input.scale.has_value());
  EXPECT_EQ(*c.input.scale, 0.056444);
  EXPECT_EQ(c.input.up, UpAxis::kZ);
  EXPECT_EQ(c.input.fps, 30.0);
  EXPECT_TRUE(c.input.mirror);

  EXPECT_EQ(c.labels.contact_velocity_mps, 0.2);
  EXPECT_EQ(c.labels.contact_height_m, 0.07);
  EXPECT_EQ(c.labels.toe_velocity_mps(), 0.25);
  EXPECT_EQ(c.labels.toe_height_m(), 0.04);
  EXPECT_EQ(c.labels.hysteresis, 1.5);
  EXPECT_EQ(c.labels.min_contact_s, 0.1);
  EXPECT_EQ(c.labels.min_gap_s, 0.2);
  ASSERT_TRUE(c.labels.gait.has_value());
  EXPECT_EQ(*c.labels.gait, GaitClass::kWalk);
  ASSERT_EQ(c.labels.gait_overrides.size(), 2u);  // sorted by pattern
  EXPECT_EQ(c.labels.gait_overrides[0], (GaitOverride{"captures/crouch/*.bvh", GaitClass::kCrouch}));
  EXPECT_EQ(c.labels.gait_overrides[1], (GaitOverride{"run_*.bvh", GaitClass::kJog}));

  EXPECT_EQ(c.terrain.mode, TerrainMode::kFit);
  EXPECT_EQ(c.terrain.sources, (std::vector<std::string>{"maps/hills.txt", "maps/steps.obj"}));
  EXPECT_EQ(c.terrain.variants, 4);
  EXPECT_EQ(c.terrain.patch_count, 500);
  EXPECT_EQ(c.terrain.patch_size_m, 3.5);
  EXPECT_EQ(c.terrain.seed, 7u);
  EXPECT_EQ(c.terrain.flat_threshold_m, 0.02);

  EXPECT_EQ(c.features.layout, Layout::kPfnn);
  EXPECT_EQ(c.features.past_frames, (std::vector<int>{2, 4, 8}));
  EXPECT_EQ(c.features.rotation, RotationEncoding::k6d);
  EXPECT_EQ(c.features.past_relative_to, PastFrame::kCurrent);

  EXPECT_EQ(c.stats.std_mode, StdMode::kPerDim);
  EXPECT_EQ(c.stats.joint_weight, 0.2);
  EXPECT_EQ(c.stats.other_weight, 0.5);
  EXPECT_EQ(c.stats.min_std, 1e-5);
  ASSERT_EQ(c.stats.blocks.size(), 2u);  // sorted by name
  EXPECT_EQ(c.stats.blocks[0], (BlockNormConfig{"fine_past", std::nullopt, 0.3}));
  EXPECT_EQ(c.stats.blocks[1], (BlockNormConfig{"trajectory", StdMode::kBlockMean, 2.0}));

  EXPECT_EQ(c.output.dir, "dataset");
  EXPECT_EQ(c.output.work, "cache");
  EXPECT_EQ(c.output.shard_rows, 5000);
  EXPECT_EQ(c.output.chunk_rows, 256);
  EXPECT_EQ(c.output.compression_level, 6);
  EXPECT_TRUE(c.output.shuffle_rows);
  EXPECT_EQ(c.output.val_fraction, 0.25);
  EXPECT_EQ(c.output.seed, 42u);
  EXPECT_TRUE(c.Check().ok());
}

TEST(ConfigTest, AlternativeSpellings) {
  Config c;
  ASSERT_TRUE(Load(std::string(kMinimal) +
                       "scale = \"auto\"\nprofile = \"auto\"\n"
                       "[labels]\ngait = \"auto\"\n"
                       "[output]\ncompression = true\n",
                   &c)
                  .ok());
  EXPECT_FALSE(c.input.scale.has_value());
  EXPECT_EQ(c.input.profile, "auto");
  EXPECT_FALSE(c.labels.gait.has_value());
  EXPECT_EQ(c.output.compression_level, 4);
  ASSERT_TRUE(Load(std::string(kMinimal) + "scale = 2\n[output]\ncompression = false\n", &c).ok());
  EXPECT_EQ(*c.input.scale, 2.0);
  EXPECT_EQ(c.output.compression_level, 0);
  // Dotted keys and inline tables are the same keys.
  ASSERT_TRUE(Load("input = { files = [\"a.bvh\"], fps = 50.0 }\nlabels.contact_height = 0.1\n", &c).ok());
  EXPECT_EQ(c.input.fps, 50.0);
  EXPECT_EQ(c.labels.contact_height_m, 0.1);
}

// One defect per row: the exact message, with its position.
struct BadCase {
  const char* name;
  std::string text;
  std::string message;
};

std::string WithInput(const std::string& rest) { return std::string(kMinimal) + rest; }

TEST(ConfigTest, EachErrorKindHasItsMessage) {
  const std::vector<BadCase> cases = {
      // Unknown keys, with and without a suggestion.
      {"typo", WithInput("[labels]\ncontact_velocty = 0.2\n"),
       "cfg.toml:4:1: labels.contact_velocty: unknown key; did you mean 'contact_velocity'?"},
      {"typo in a table name", WithInput("[label]\ncontact_velocity = 0.2\n"),
       "cfg.toml:3:2: label: unknown key; did you mean 'labels'?"},
      {"key in the wrong table", WithInput("[labels]\nfps = 30\n"),
       "cfg.toml:4:1: labels.fps: unknown key; did you mean 'input.fps'?"},
      {"key at the top level", "fps = 30\n" + std::string(kMinimal),
       "cfg.toml:1:1: fps: unknown key; did you mean 'input.fps'?"},
      {"case", WithInput("FPS = 30\n"),
       "cfg.toml:3:1: input.FPS: unknown key; did you mean 'fps'?"},
      {"unknown key, nothing close", WithInput("[output]\ncolour = \"red\"\n"),
       "cfg.toml:4:1: output.colour: unknown key"},
      {"unknown block key", WithInput("[stats.blocks.x]\nwieght = 1.0\n"),
       "cfg.toml:4:1: stats.blocks.x.wieght: unknown key; did you mean 'weight'?"},
      // Wrong types.
      {"bool as string", WithInput("mirror = \"yes\"\n"),
       "cfg.toml:3:10: input.mirror: expected a boolean (true or false), got a string"},
      {"number as string", WithInput("[labels]\ncontact_height = \"5cm\"\n"),
       "cfg.toml:4:18: labels.contact_height: expected a number (m), got a string"},
      {"integer as float", WithInput("[terrain]\nvariants = 2.5\n"),
       "cfg.toml:4:12: terrain.variants: expected an integer, got a float"},
      {"table as value", WithInput("labels = 3\n"),
       "cfg.toml:3:1: input.labels: unknown key"},
      {"table as value at the top", "labels = 3\n" + std::string(kMinimal),
       "cfg.toml:1:10: labels: expected a table, got an integer"},
      {"files element", "[input]\nfiles = [\"a.bvh\", 3]\n",
       "cfg.toml:2:19: input.files[1]: expected a string (glob), got an integer"},
      {"files not an array", "[input]\nfiles = 3\n",
       "cfg.toml:2:9: input.files: expected an array of globs, got an integer"},
      {"past_frames element", WithInput("[features]\npast_frames = [1, 2.0]\n"),
       "cfg.toml:4:19: features.past_frames[1]: expected an integer (frames), got a float"},
      {"date", WithInput("[output]\nseed = 1979-05-27\n"),
       "cfg.toml:4:8: output.seed: expected an integer, got a date"},
      {"compression type", WithInput("[output]\ncompression = \"gzip\"\n"),
       "cfg.toml:4:15: output.compression: expected false, true or a gzip level in [0, 9], got a "
       "string"},
      // Out of range.
      {"negative velocity", WithInput("[labels]\ncontact_velocity = -0.5\n"),
       "cfg.toml:4:20: labels.contact_velocity: expected a number > 0 (m/s), got -0.5"},
      {"negative toe height", WithInput("[labels]\ncontact_height_toe = -1\n"),
       "cfg.toml:4:22: labels.contact_height_toe: expected a number > 0 (m), got -1"},
      {"nan velocity", WithInput("[labels]\ncontact_velocity = nan\n"),
       "cfg.toml:4:20: labels.contact_velocity: expected a number > 0 (m/s), got nan"},
      {"hysteresis below 1", WithInput("[labels]\nhysteresis = 0.5\n"),
       "cfg.toml:4:14: labels.hysteresis: expected a number >= 1 (ratio), got 0.5"},
      {"negative duration", WithInput("[labels]\nmin_gap_s = -0.1\n"),
       "cfg.toml:4:13: labels.min_gap_s: expected a number >= 0 (s), got -0.1"},
      {"fps zero", WithInput("fps = 0\n"),
       "cfg.toml:3:7: input.fps: expected a number in (0, 1000] (frames/s), got 0"},
      {"fps too high", WithInput("fps = 1000.5\n"),
       "cfg.toml:3:7: input.fps: expected a number in (0, 1000] (frames/s), got 1000.5"},
      {"scale zero", WithInput("scale = 0\n"),
       "cfg.toml:3:9: input.scale: expected \"auto\" or a number > 0 (file units -> metres), got 0"},
      {"val_fraction one", WithInput("[output]\nval_fraction = 1.0\n"),
       "cfg.toml:4:16: output.val_fraction: expected a number in [0, 1), got 1"},
      {"val_fraction negative", WithInput("[output]\nval_fraction = -0.1\n"),
       "cfg.toml:4:16: output.val_fraction: expected a number in [0, 1), got -0.1"},
      {"empty past_frames", WithInput("[features]\npast_frames = []\n"),
       "cfg.toml:4:15: features.past_frames: expected a non-empty array of frame offsets >= 1, "
       "e.g. [1, 10, 20, 30, 40]"},
      {"non-positive past frame", WithInput("[features]\npast_frames = [0, 10]\n"),
       "cfg.toml:4:16: features.past_frames[0]: expected an integer in [1, 100000], got 0"},
      {"non-increasing past frames", WithInput("[features]\npast_frames = [1, 20, 20]\n"),
       "cfg.toml:4:23: features.past_frames[2]: expected strictly increasing frame offsets, got 20 "
       "after 20"},
      {"variants zero", WithInput("[terrain]\nvariants = 0\n"),
       "cfg.toml:4:12: terrain.variants: expected an integer in [1, 65535], got 0"},
      {"variants beyond int", WithInput("[terrain]\nvariants = 10000000000\n"),
       "cfg.toml:4:12: terrain.variants: expected an integer in [1, 65535], got 10000000000"},
      {"variants above patch_count", WithInput("[terrain]\npatch_count = 5\n"),
       "cfg.toml:4:15: terrain.variants: expected at most terrain.patch_count (5) variants, got 10"},
      {"shard_rows zero", WithInput("[output]\nshard_rows = 0\n"),
       "cfg.toml:4:14: output.shard_rows: expected an integer >= 1, got 0"},
      {"compression level", WithInput("[output]\ncompression = 12\n"),
       "cfg.toml:4:15: output.compression: expected false, true or a gzip level in [0, 9], got 12"},
      {"negative seed", WithInput("[terrain]\nseed = -1\n"),
       "cfg.toml:4:8: terrain.seed: expected an integer in [0, 2^63), got -1"},
      {"zero weight", WithInput("[stats]\njoint_weight = 0\n"),
       "cfg.toml:4:16: stats.joint_weight: expected a number > 0, got 0"},
      {"zero block weight", WithInput("[stats.blocks.x]\nweight = 0.0\n"),
       "cfg.toml:4:10: stats.blocks.x.weight: expected a number > 0, got 0"},
      {"empty path", WithInput("[output]\ndir = \"\"\n"),
       "cfg.toml:4:7: output.dir: expected a non-empty path"},
      {"empty glob", "[input]\nfiles = [\"\"]\n",
       "cfg.toml:2:10: input.files[0]: expected a non-empty glob"},
      // Unknown enum strings list the allowed values.
      {"layout", WithInput("[features]\nlayout = \"pfn\"\n"),
       "cfg.toml:4:10: features.layout: expected one of \"mcst\", \"pfnn\", got \"pfn\""},
      {"up", WithInput("up = \"x\"\n"),
       "cfg.toml:3:6: input.up: expected one of \"y\", \"z\", got \"x\""},
      {"terrain mode", WithInput("[terrain]\nmode = \"hills\"\n"),
       "cfg.toml:4:8: terrain.mode: expected one of \"flat\", \"fit\", got \"hills\""},
      {"rotation", WithInput("[features]\nrotation = \"euler\"\n"),
       "cfg.toml:4:12: features.rotation: expected one of \"log\", \"quat\", \"6d\", got \"euler\""},
      {"past_relative_to", WithInput("[features]\npast_relative_to = 1\n"),
       "cfg.toml:4:20: features.past_relative_to: expected one of \"own\", \"current\", got an "
       "integer"},
      {"std_mode", WithInput("[stats]\nstd_mode = \"mean\"\n"),
       "cfg.toml:4:12: stats.std_mode: expected one of \"block_mean\", \"per_dim\", got \"mean\""},
      {"gait", WithInput("[labels]\ngait = \"run\"\n"),
       "cfg.toml:4:8: labels.gait: expected \"auto\" or one of \"stand\", \"walk\", \"jog\", "
       "\"jump\", \"crouch\", got \"run\""},
      {"gait override", WithInput("[labels.gait_overrides]\n\"*.bvh\" = \"auto\"\n"),
       "cfg.toml:4:11: labels.gait_overrides.\"*.bvh\": expected one of \"stand\", \"walk\", "
       "\"jog\", \"jump\", \"crouch\", got \"auto\""},
      {"scale string", WithInput("scale = \"cm\"\n"),
       "cfg.toml:3:9: input.scale: expected \"auto\" or a number > 0 (file units -> metres), got "
       "\"cm\""},
      // Missing required key.
      {"no input table", "[labels]\ncontact_height = 0.1\n",
       "cfg.toml:1:1: input.files: required key is missing; expected an [input] table with files = "
       "[\"captures/*.bvh\"]"},
      {"no files key", "[labels]\ncontact_height = 0.1\n[input]\nfps = 30\n",
       "cfg.toml:3:1: input.files: required key is missing; expected an array of globs, e.g. files "
       "= [\"captures/*.bvh\"]"},
      {"empty files", "[input]\nfiles = []\n",
       "cfg.toml:2:9: input.files: expected at least one glob, e.g. files = [\"captures/*.bvh\"]"},
      // TOML syntax errors: toml++ 3.3's description at its position; parsing stops there.
      {"syntax: missing value", WithInput("[labels]\ncontact_height =\n"),
       "cfg.toml:4:17: TOML syntax error: Error while parsing key-value pair: expected value, saw "
       "'\\n'"},
      {"syntax: duplicate key", WithInput("fps = 30\nfps = 60\n"),
       "cfg.toml:4:7: TOML syntax error: Error while parsing key-value pair: cannot redefine "
       "existing integer 'fps'"},
      {"syntax: unterminated string", WithInput("[output]\ndir = \"out\n"),
       "cfg.toml:4:11: TOML syntax error: Error while parsing string: unescaped control characters "
       "other than TAB (U+0009) are explicitly prohibited"},
      {"syntax: bad table header", WithInput("[labels\n"),
       "cfg.toml:3:8: TOML syntax error: Error while parsing table header: expected ']', saw "
       "'\\n'"},
  };
  for (const BadCase& bad : cases) {
    EXPECT_EQ(LoadError(bad.text), bad.message) << bad.name;
  }
}

TEST(ConfigTest, AllErrorsAreReportedAtOnceInFileOrder) {
  const std::string text = R"([output]
val_fraction = 1.5
[labels]
contact_velocity = -1
contact_velocty = 0.2
[features]
layout = "pfn"
past_frames = []
[input]
fps = 0
mirror = 1
)";
  EXPECT_EQ(LoadError(text),
            "cfg.toml:2:16: output.val_fraction: expected a number in [0, 1), got 1.5\n"
            "cfg.toml:4:20: labels.contact_velocity: expected a number > 0 (m/s), got -1\n"
            "cfg.toml:5:1: labels.contact_velocty: unknown key; did you mean 'contact_velocity'?\n"
            "cfg.toml:7:10: features.layout: expected one of \"mcst\", \"pfnn\", got \"pfn\"\n"
            "cfg.toml:8:15: features.past_frames: expected a non-empty array of frame offsets >= 1, "
            "e.g. [1, 10, 20, 30, 40]\n"
            "cfg.toml:9:1: input.files: required key is missing; expected an array of globs, e.g. "
            "files = [\"captures/*.bvh\"]\n"
            "cfg.toml:10:7: input.fps: expected a number in (0, 1000] (frames/s), got 0\n"
            "cfg.toml:11:10: input.mirror: expected a boolean (true or false), got an integer");
}

TEST(ConfigTest, ConfigErrorsExitWithCodeTwo) {
  Config c;
  const Status status = Load("[input]\n", &c);
  EXPECT_EQ(status.ExitCode(), 2);
}

TEST(ConfigTest, CheckReportsEveryProblemOfAConfigBuiltInCode) {
  Config c;
  EXPECT_EQ(c.Check().message(), "input.files: expected at least one glob, e.g. files = [\"captures/*.bvh\"]");
  c.input.files = {"a.bvh"};
  EXPECT_TRUE(c.Check().ok());
  c.input.fps = 2000;
  c.labels.contact_velocity_mps = -0.1;
  c.labels.contact_velocity_toe_mps = 0.0;
  c.features.past_frames = {10, 5};
  c.terrain.variants = 0;
  c.output.val_fraction = 1.0;
  c.output.compression_level = 10;
  c.output.seed = ~std::uint64_t{0};
  c.stats.blocks = {{"x", std::nullopt, -1.0}, {"x", std::nullopt, std::nullopt}};
  c.labels.gait_overrides = {{"", GaitClass::kWalk}};
  const Status status = c.Check();
  EXPECT_EQ(status.kind(), ErrorKind::kConfig);
  EXPECT_EQ(status.message(),
            "input.fps: expected a number in (0, 1000] (frames/s), got 2000\n"
            "labels.contact_velocity: expected a number > 0 (m/s), got -0.1\n"
            "labels.contact_velocity_toe: expected a number > 0 (m/s), got 0\n"
            "labels.gait_overrides.\"\": expected a non-empty glob\n"
            "terrain.variants: expected an integer in [1, 65535], got 0\n"
            "features.past_frames[1]: expected strictly increasing frame offsets, got 5 after 10\n"
            "stats.blocks.x.weight: expected a number > 0, got -1\n"
            "stats.blocks.x: duplicate block\n"
            "output.compression: expected false, true or a gzip level in [0, 9], got 10\n"
            "output.val_fraction: expected a number in [0, 1), got 1\n"
            "output.seed: expected an integer in [0, 2^63), got 18446744073709551615");
}

TEST(ConfigTest, ToStringSpellsTheConfigValues) {
  EXPECT_EQ(ToString(UpAxis::kZ), "z");
  EXPECT_EQ(ToString(GaitClass::kCrouch), "crouch");
  EXPECT_EQ(ToString(TerrainMode::kFit), "fit");
  EXPECT_EQ(ToString(Layout::kPfnn), "pfnn");
  EXPECT_EQ(ToString(RotationEncoding::k6d), "6d");
  EXPECT_EQ(ToString(PastFrame::kCurrent), "current");
  EXPECT_EQ(ToString(StdMode::kPerDim), "per_dim");
}

// A scratch directory removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("mocapforge_config_test_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

TEST(ConfigTest, PathsAreResolvedAgainstTheConfigDirectory) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "project" / "configs";
  WriteText(dir / "run.toml", R"([input]
files = ["../captures/*.bvh", "/abs/data/**/*.bvh", "./local.bvh"]
profile = "profiles/cmu31.toml"
[labels.gait_overrides]
"run_*.bvh" = "jog"
"../captures/walk/*.bvh" = "walk"
[terrain]
sources = ["maps/a.txt"]
[output]
dir = "../out/demo/"
work = "/scratch/work"
)");
  // A relative path to the config file: the directory is made absolute.
  const fs::path cwd = fs::current_path();
  fs::current_path(tmp.path());
  Config c;
  const Status status = LoadConfigFile("project/configs/run.toml", &c);
  fs::current_path(cwd);
  ASSERT_TRUE(status.ok()) << status.message();
  const std::string root = tmp.path().string();
  EXPECT_EQ(c.config_dir, root + "/project/configs");
  EXPECT_EQ(c.input.files, (std::vector<std::string>{root + "/project/captures/*.bvh",
                                                     "/abs/data/**/*.bvh",
                                                     root + "/project/configs/local.bvh"}));
  EXPECT_EQ(c.input.profile, root + "/project/configs/profiles/cmu31.toml");
  ASSERT_EQ(c.labels.gait_overrides.size(), 2u);
  EXPECT_EQ(c.labels.gait_overrides[0].pattern, root + "/project/captures/walk/*.bvh");
  EXPECT_EQ(c.labels.gait_overrides[1].pattern, "run_*.bvh");  // a file-name pattern stays
  EXPECT_EQ(c.terrain.sources, std::vector<std::string>{root + "/project/configs/maps/a.txt"});
  EXPECT_EQ(c.output.dir, root + "/project/out/demo");
  EXPECT_EQ(c.output.work, "/scratch/work");

  // "auto" is not a path.
  WriteText(dir / "auto.toml", "[input]\nfiles = [\"a.bvh\"]\nprofile = \"auto\"\n");
  ASSERT_TRUE(LoadConfigFile((dir / "auto.toml").string(), &c).ok());
  EXPECT_EQ(c.input.profile, "auto");
  EXPECT_EQ(c.output.dir, dir.string() + "/out");  // defaults are resolved too
  EXPECT_EQ(c.output.work, dir.string() + "/work");
}

TEST(ConfigTest, FileErrorsNameTheFile) {
  TempDir tmp;
  Config c;
  const std::string missing = (tmp.path() / "missing.toml").string();
  Status status = LoadConfigFile(missing, &c);
  EXPECT_EQ(status.kind(), ErrorKind::kConfig);
  EXPECT_EQ(status.message().rfind("cannot read config: " + missing + ": cannot open", 0), 0u)
      << status.message();
  WriteText(tmp.path() / "bad.toml", "[input]\nfiles = [\"a.bvh\"]\nfps = -1\n");
  const std::string bad = (tmp.path() / "bad.toml").string();
  status = LoadConfigFile(bad, &c);
  EXPECT_EQ(status.message(), bad + ":3:7: input.fps: expected a number in (0, 1000] (frames/s), got -1");
}

TEST(ConfigTest, RoundTripOfTheDefaults) {
  Config c;
  c.input.files = {"a.bvh"};
  const std::string toml = ToToml(c);
  Config back;
  const Status status = Load(toml, &back);
  ASSERT_TRUE(status.ok()) << status.message() << "\n" << toml;
  EXPECT_EQ(back, c) << toml;
  EXPECT_EQ(ToToml(back), toml);
}

TEST(ConfigTest, RoundTripOfEveryKey) {
  Config c;
  ASSERT_TRUE(Load(kFull, &c).ok());
  const std::string toml = ToToml(c);
  Config back;
  const Status status = Load(toml, &back);
  ASSERT_TRUE(status.ok()) << status.message() << "\n" << toml;
  EXPECT_EQ(back, c) << toml;
}

TEST(ConfigTest, RoundTripOfAwkwardValues) {
  Config c;
  c.input.files = {"with \"quotes\" and \\ backslash", "tab\there", "ünïcödé/*.bvh"};
  c.input.scale = 0.1 + 0.2;  // not a short decimal
  c.input.fps = 59.94;
  c.labels.contact_velocity_mps = 1.0 / 3.0;
  c.labels.contact_height_toe_m = 1e-300;
  c.labels.gait_overrides = {{"a b.bvh", GaitClass::kStand}, {"x.y=z", GaitClass::kJump}};
  c.stats.blocks = {{"odd name", StdMode::kPerDim, std::nullopt}};
  c.stats.min_std = 1e-12;
  c.terrain.seed = (std::uint64_t{1} << 63) - 1;
  c.output.shard_rows = std::int64_t{1} << 40;
  c.output.compression_level = 9;
  c.output.val_fraction = 0.0;
  ASSERT_TRUE(c.Check().ok()) << c.Check().message();
  const std::string toml = ToToml(c);
  Config back;
  const Status status = Load(toml, &back);
  ASSERT_TRUE(status.ok()) << status.message() << "\n" << toml;
  EXPECT_EQ(back, c) << toml;
}

TEST(ConfigTest, RoundTripOfResolvedPaths) {
  TempDir tmp;
  WriteText(tmp.path() / "c.toml", kFull);
  Config c;
  ASSERT_TRUE(LoadConfigFile((tmp.path() / "c.toml").string(), &c).ok());
  // The effective config, as written into the work directory, read back from elsewhere.
  const std::string toml = ToToml(c);
  WriteText(tmp.path() / "work" / "config.toml", toml);
  Config back;
  const Status status = LoadConfigFile((tmp.path() / "work" / "config.toml").string(), &back);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(back.config_dir, (tmp.path() / "work").string());
  back.config_dir = c.config_dir;
  EXPECT_EQ(back, c) << toml;
}

#ifdef MOCAPFORGE_SAMPLES_DIR
TEST(ConfigTest, DemoConfigLoads) {
  Config c;
  const std::string samples = MOCAPFORGE_SAMPLES_DIR;
  const Status status = LoadConfigFile(samples + "/demo.toml", &c);
  ASSERT_TRUE(status.ok()) << status.message();
  const std::string dir = fs::path(samples).lexically_normal().string();
  EXPECT_EQ(c.input.files, std::vector<std::string>{dir + "/cmu/*.bvh"});
  EXPECT_EQ(c.input.profile, dir + "/profiles/cmu31.toml");
  EXPECT_FALSE(c.input.scale.has_value());
  EXPECT_EQ(c.input.fps, 60.0);
  EXPECT_TRUE(c.input.mirror);
  EXPECT_EQ(c.terrain.mode, TerrainMode::kFit);
  EXPECT_EQ(c.terrain.variants, 10);
  EXPECT_EQ(c.terrain.flat_threshold_m, 0.0);  // the capture's floor is flat: fitted anyway
  EXPECT_TRUE(c.terrain.sources.empty());      // generated maps
  EXPECT_EQ(c.labels, LabelsConfig{});         // the measured contact defaults
  EXPECT_EQ(c.features.layout, Layout::kMcst);
  EXPECT_EQ(c.output.dir, fs::path(dir).parent_path().string() + "/out/demo");
  EXPECT_EQ(c.output.work, fs::path(dir).parent_path().string() + "/work/demo");
}
#endif

}  // namespace
}  // namespace mocapforge::formats
