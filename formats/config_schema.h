// The config schema shared by the config reader (config.cc), its checks (config_check.cc) and
// its writer (config_write.cc): enum spellings, the keys of every table, the limits, and the
// range checks that report problems by key path. Internal to formats/config*.cc. Constant
// data and pure functions: thread-safe.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "formats/config.h"

namespace mocapforge::formats::config_schema {

// ---------------------------------------------------------------------------------------------
// Names and enum spellings.

template <class E>
struct EnumName {
  std::string_view name;
  E value;
};

inline constexpr std::array<EnumName<UpAxis>, 2> kUpAxes{{{"y", UpAxis::kY}, {"z", UpAxis::kZ}}};
inline constexpr std::array<EnumName<GaitClass>, 5> kGaits{{{"stand", GaitClass::kStand},
                                                     {"walk", GaitClass::kWalk},
                                                     {"jog", GaitClass::kJog},
                                                     {"jump", GaitClass::kJump},
                                                     {"crouch", GaitClass::kCrouch}}};
inline constexpr std::array<EnumName<TerrainMode>, 2> kTerrainModes{
    {{"flat", TerrainMode::kFlat}, {"fit", TerrainMode::kFit}}};
inline constexpr std::array<EnumName<Layout>, 2> kLayouts{{{"mcst", Layout::kMcst}, {"pfnn", Layout::kPfnn}}};
inline constexpr std::array<EnumName<RotationEncoding>, 3> kRotations{{{"log", RotationEncoding::kLog},
                                                                {"quat", RotationEncoding::kQuat},
                                                                {"6d", RotationEncoding::k6d}}};
inline constexpr std::array<EnumName<PastFrame>, 2> kPastFrames{
    {{"own", PastFrame::kOwn}, {"current", PastFrame::kCurrent}}};
inline constexpr std::array<EnumName<StdMode>, 2> kStdModes{
    {{"block_mean", StdMode::kBlockMean}, {"per_dim", StdMode::kPerDim}}};

template <class E, std::size_t N>
std::string_view NameOf(const std::array<EnumName<E>, N>& names, E value) {
  for (const auto& n : names) {
    if (n.value == value) return n.name;
  }
  return "?";
}

// `"a", "b", "c"`
template <class E, std::size_t N>
std::string AllowedList(const std::array<EnumName<E>, N>& names) {
  std::string text;
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0) text += ", ";
    text += '"';
    text.append(names[i].name);
    text += '"';
  }
  return text;
}

// Keys of every table, in the order ToToml writes them.
inline constexpr std::array<std::string_view, 6> kInputKeys{"files", "profile", "scale", "up", "fps",
                                                     "mirror"};
inline constexpr std::array<std::string_view, 9> kLabelsKeys{
    "contact_velocity", "contact_height", "contact_velocity_toe", "contact_height_toe",
    "hysteresis",       "min_contact_s",  "min_gap_s",            "gait",
    "gait_overrides"};
inline constexpr std::array<std::string_view, 10> kTerrainKeys{
    "mode", "sources",          "variants", "patch_count",  "patch_size_m",
    "seed", "flat_threshold_m", "cell_m",   "height_scale", "generated"};
inline constexpr std::array<std::string_view, 4> kFeaturesKeys{"layout", "past_frames", "rotation",
                                                        "past_relative_to"};
inline constexpr std::array<std::string_view, 5> kStatsKeys{"std_mode", "joint_weight", "other_weight",
                                                     "min_std", "blocks"};
inline constexpr std::array<std::string_view, 2> kBlockKeys{"std_mode", "weight"};
inline constexpr std::array<std::string_view, 8> kOutputKeys{"dir",         "work",         "shard_rows",
                                                      "chunk_rows",  "compression",  "shuffle_rows",
                                                      "val_fraction", "seed"};

struct TableKeys {
  std::string_view table;
  const std::string_view* keys;
  std::size_t count;
};
inline constexpr std::array<TableKeys, 6> kTables{{
    {"input", kInputKeys.data(), kInputKeys.size()},
    {"labels", kLabelsKeys.data(), kLabelsKeys.size()},
    {"terrain", kTerrainKeys.data(), kTerrainKeys.size()},
    {"features", kFeaturesKeys.data(), kFeaturesKeys.size()},
    {"stats", kStatsKeys.data(), kStatsKeys.size()},
    {"output", kOutputKeys.data(), kOutputKeys.size()},
}};

inline constexpr int kMaxVariants = 65535;            // /terrain is uint16 in the shards
inline constexpr int kMaxPatchCount = 10'000'000;
inline constexpr int kMaxPastFrame = 100'000;
inline constexpr int kCompressionLevelForTrue = 4;    // h5py's default gzip level
inline constexpr std::uint64_t kMaxSeed = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());

// ---------------------------------------------------------------------------------------------
// Range checks shared by Config::Check() and LoadConfig.

struct Issue {
  std::string path;     // key path the problem is about, e.g. "labels.contact_velocity"
  std::string message;  // "expected ..., got ..."
  std::string alt;      // another key to locate the problem by when `path` is not in the file
};

class Issues {
 public:
  void Add(std::string path, std::string message, std::string alt = {}) {
    list_.push_back({std::move(path), std::move(message), std::move(alt)});
  }
  const std::vector<Issue>& list() const { return list_; }

 private:
  std::vector<Issue> list_;
};


// Adds "expected an integer in [lo, hi] (or >= lo), got v" unless lo <= v <= hi.
void CheckIntRange(Issues* issues, const std::string& path, std::int64_t v, std::int64_t lo,
                   std::int64_t hi);
// Every range check of every member of `c`, in member order.
void CheckRanges(const Config& c, Issues* issues);

}  // namespace mocapforge::formats::config_schema
