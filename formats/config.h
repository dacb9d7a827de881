// Config: the options of one pipeline run, read from one TOML file (DESIGN.md section 7b;
// docs/config.md documents every key). Units are physical (m, m/s, s), never per frame; paths
// are stored resolved against the config file's directory. Value types, parsing is pure:
// thread-safe. toml++ stays inside config.cc.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "formats/status.h"

namespace mocapforge::formats {

enum class UpAxis : std::uint8_t { kY = 0, kZ = 1 };                 // "y", "z"
// Gait classes in the order of DESIGN.md section 3.
enum class GaitClass : std::uint8_t { kStand = 0, kWalk, kJog, kJump, kCrouch };
enum class TerrainMode : std::uint8_t { kFlat = 0, kFit = 1 };       // "flat", "fit"
enum class Layout : std::uint8_t { kMcst = 0, kPfnn = 1 };           // "mcst", "pfnn"
enum class RotationEncoding : std::uint8_t { kLog = 0, kQuat, k6d };  // "log", "quat", "6d"
enum class PastFrame : std::uint8_t { kOwn = 0, kCurrent = 1 };      // "own", "current"
enum class StdMode : std::uint8_t { kBlockMean = 0, kPerDim = 1 };   // "block_mean", "per_dim"

// The spelling used in config files ("y", "walk", "fit", ...).
std::string_view ToString(UpAxis v);
std::string_view ToString(GaitClass v);
std::string_view ToString(TerrainMode v);
std::string_view ToString(Layout v);
std::string_view ToString(RotationEncoding v);
std::string_view ToString(PastFrame v);
std::string_view ToString(StdMode v);

// [input]
struct InputConfig {
  // Globs of BVH files, resolved against the config directory ("**" allowed). Required.
  std::vector<std::string> files;
  // "auto" (infer roles from joint names and the tree) or a resolved path to a profile TOML.
  std::string profile = "auto";
  // File units -> metres factor; nullopt = "auto" (guessed from the skeleton's height).
  std::optional<double> scale;
  UpAxis up = UpAxis::kY;  // the file's up axis; canonical space is Y up
  double fps = 60.0;       // canonical frame rate after resampling, frames/s, in (0, 1000]
  bool mirror = false;     // also emit the left/right mirrored copy of every clip
  bool operator==(const InputConfig&) const = default;
};

// A gait label for every moving frame of the BVH files that match `pattern` (a glob). A
// pattern without '/' is matched against the file name; one with '/' is resolved against the
// config directory and matched against the whole path.
struct GaitOverride {
  std::string pattern;
  GaitClass gait = GaitClass::kWalk;
  bool operator==(const GaitOverride&) const = default;
};

// [labels]
struct LabelsConfig {
  // Defaults measured on ../shared/corpus: docs/labels.md (features::ContactOptions takes them).
  double contact_velocity_mps = 0.8;  // heel in contact below this speed, m/s, > 0
  double contact_height_m = 0.05;     // ... and below this height above the ground, m, > 0
  // Toe thresholds; nullopt = the heel value (`contacts --velocity/--height` clear them). The toe
  // speed defaults to its own measured value, so setting contact_velocity alone leaves it.
  // m/s and m, > 0.
  std::optional<double> contact_velocity_toe_mps = 0.6;
  std::optional<double> contact_height_toe_m;
  // A contact ends only when speed or height exceeds threshold * hysteresis (>= 1).
  double hysteresis = 1.25;
  double min_contact_s = 0.05;  // shorter contacts are dropped, s, >= 0
  double min_gap_s = 0.05;      // shorter gaps between two contacts are filled, s, >= 0
  // nullopt = "auto": annotation files, then gait_overrides, then automatic labels.
  // Set: that label for every moving frame of every clip.
  std::optional<GaitClass> gait;
  std::vector<GaitOverride> gait_overrides;  // sorted by pattern; the longest match wins

  double toe_velocity_mps() const { return contact_velocity_toe_mps.value_or(contact_velocity_mps); }
  double toe_height_m() const { return contact_height_toe_m.value_or(contact_height_m); }
  bool operator==(const LabelsConfig&) const = default;
};

// [terrain]
struct TerrainConfig {
  TerrainMode mode = TerrainMode::kFlat;
  // Heightmaps (.txt grids, .pgm, .f32/.raw) or meshes (.obj): resolved paths or globs. Empty
  // with mode = "fit": procedural terrain is generated.
  std::vector<std::string> sources;
  int variants = 10;             // best-fitting patches kept per segment, [1, 65535]
  int patch_count = 20000;       // patches sampled from the sources, >= variants
  double patch_size_m = 5.0;     // side of a square patch, m, > 0
  std::uint64_t seed = 1;        // patch sampling and terrain generation, [0, 2^63)
  // With mode = "fit", a segment whose foot-down heights span less than this is flat (a plane
  // at the mean foot-down height), m, >= 0.
  double flat_threshold_m = 0.05;
  // Heightmap sources: metres between samples and metres per stored unit (PGM: metres at
  // maxval). None of the formats stores them (docs/terrain.md).
  double cell_m = 0.1;
  double height_scale = 1.0;
  // Procedural maps generated when `sources` is empty (256 x 256 cells of 0.1 m each), >= 1.
  int generated = 6;
  bool operator==(const TerrainConfig&) const = default;
};

// [features]
struct FeaturesConfig {
  Layout layout = Layout::kMcst;
  // Offsets k of the past frames i-k, frames at the canonical rate; strictly increasing, >= 1.
  std::vector<int> past_frames = {1, 10, 20, 30, 40};
  RotationEncoding rotation = RotationEncoding::kLog;  // joint rotations in Y
  PastFrame past_relative_to = PastFrame::kOwn;        // root frame of the past poses
  bool operator==(const FeaturesConfig&) const = default;
};

// A per-block exception to the [stats] defaults; `block` is a block name of the layout.
struct BlockNormConfig {
  std::string block;
  std::optional<StdMode> std_mode;  // nullopt = stats.std_mode
  std::optional<double> weight;     // nullopt = stats.joint_weight or stats.other_weight
  bool operator==(const BlockNormConfig&) const = default;
};

// [stats] normalisation (DESIGN.md section 6): stored std = std / w.
struct StatsConfig {
  StdMode std_mode = StdMode::kBlockMean;  // default for every block
  double joint_weight = 0.1;  // w of the joint input blocks (fine and coarse past), > 0
  double other_weight = 1.0;  // w of every other block, > 0
  double min_std = 1e-6;      // columns with a smaller std get std 1 (column units), > 0
  std::vector<BlockNormConfig> blocks;  // sorted by block name, unique
  bool operator==(const StatsConfig&) const = default;
};

// [output]
struct OutputConfig {
  std::string dir = "out";          // dataset directory (resolved)
  std::string work = "work";        // work directory, per-clip cache (resolved)
  std::int64_t shard_rows = 100000; // rows per shard, >= 1
  // HDF5 chunk rows, >= 0 (capped at a shard's rows); 0 = auto: rows of about 1 MiB per chunk.
  std::int64_t chunk_rows = 0;
  int compression_level = 0;        // gzip level 1..9; 0 = off (TOML: false, true = 4, or 0..9)
  bool shuffle_rows = false;        // shuffle rows within each shard with `seed`
  double val_fraction = 0.1;        // share of clips in the validation split, [0, 1)
  std::uint64_t seed = 1;           // train/validation split and row shuffle, [0, 2^63)
  bool operator==(const OutputConfig&) const = default;
};

struct Config {
  InputConfig input;
  LabelsConfig labels;
  TerrainConfig terrain;
  FeaturesConfig features;
  StatsConfig stats;
  OutputConfig output;
  // Absolute directory of the config file that relative paths were resolved against; empty
  // when loaded from memory without a base directory (paths then kept as written).
  std::string config_dir;

  // Range checks of every member, all problems at once, one per line: "key.path: expected
  // ...". For configs built in code; LoadConfig runs the same checks with file positions.
  Status Check() const;
  bool operator==(const Config&) const = default;
};

// Parses a config held in memory. `source_name` is used in messages only
// ("source:line:column: key.path: ..."). Relative paths are resolved against `base_dir` when it
// is non-empty, else kept as written; out->config_dir = base_dir. Every problem (syntax, unknown
// key, wrong type, bad value, missing input.files) is collected and reported at once, one per
// line, sorted by position, as ErrorKind::kConfig. TOML syntax stops at the first error.
Status LoadConfig(std::string_view text, std::string_view source_name, Config* out,
                  const std::string& base_dir = {});

// Reads `path` and parses it with base_dir = the file's absolute directory. A missing or
// unreadable file is a kConfig error naming the path.
Status LoadConfigFile(const std::string& path, Config* out);

// The effective config as TOML, every key written with its value (defaults filled in), units in
// comments. LoadConfig(ToToml(c)) == c for any c with c.Check().ok() (config_dir aside, which is
// written as a comment). Unset optional keys (toe thresholds) are written as comments.
std::string ToToml(const Config& config);

}  // namespace mocapforge::formats
