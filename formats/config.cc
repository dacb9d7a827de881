// Reading a config: toml++ parses the text, the Loader walks the tree once, recording every
// key's position and collecting every problem (config.h: LoadConfig, LoadConfigFile).
#include "formats/config.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <system_error>
#include <utility>

#include <toml++/toml.h>

#include "formats/config_schema.h"
#include "formats/file_io.h"
#include "formats/toml_node.h"
#include "formats/toml_text.h"

namespace mocapforge::formats {
namespace {

using namespace config_schema;  // the schema is this file's vocabulary

// ---------------------------------------------------------------------------------------------
// Suggestions for unknown keys.

char Lower(char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c; }

// Levenshtein distance, ignoring ASCII case.
std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      const std::size_t cost = Lower(a[i - 1]) == Lower(b[j - 1]) ? 0 : 1;
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + cost});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// The known key closest to `key`, or "" when none is close enough to be a typo.
std::string_view NearestKey(std::string_view key, const std::string_view* known, std::size_t count) {
  const std::size_t limit = key.size() <= 3 ? 1 : key.size() <= 8 ? 2 : 3;
  std::string_view best;
  std::size_t best_distance = limit + 1;
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t d = EditDistance(key, known[i]);
    if (d < best_distance) {
      best = known[i];
      best_distance = d;
    }
  }
  return best;
}

// "table.key" when `key` is exactly a key of another table than `table`, else "".
std::string OtherTableFor(std::string_view key, std::string_view table) {
  for (const TableKeys& t : kTables) {
    if (t.table == table) continue;
    for (std::size_t i = 0; i < t.count; ++i) {
      if (t.keys[i] == key) return std::string(t.table) + "." + std::string(key);
    }
  }
  return {};
}

// ---------------------------------------------------------------------------------------------
// Paths.

// Resolves `p` against `base` (lexically: no file system access, globs survive). Empty strings
// and an empty base leave `p` as written.
std::string ResolvePath(const std::string& base, const std::string& p) {
  if (base.empty() || p.empty()) return p;
  std::filesystem::path full = std::filesystem::path(p);
  if (full.is_relative()) full = std::filesystem::path(base) / full;
  std::string text = full.lexically_normal().string();
  while (text.size() > 1 && text.back() == '/') text.pop_back();
  return text;
}

// ---------------------------------------------------------------------------------------------
// The loader: walks the toml++ tree once, records every key's position, collects every error.

struct Position {
  std::size_t line = 1;
  std::size_t column = 1;
};

Position PositionOf(const toml::source_region& region) {
  Position p;
  if (region.begin.line > 0) p.line = region.begin.line;
  if (region.begin.column > 0) p.column = region.begin.column;
  return p;
}


class Loader {
 public:
  Loader(std::string_view source, std::string base_dir)
      : source_(source), base_(std::move(base_dir)) {}

  void Load(const toml::table& root, Config* c);
  // Runs the range checks on `c` (unless a syntax error stopped parsing) and returns every
  // problem found, sorted by position.
  Status Finish(const Config& c);
  void SyntaxError(Position where, std::string_view description) {
    syntax_error_ = true;
    // toml++ quotes the offending character as is, so a line end in it ("expected 'inf', saw
    // 'i\n'") split the message over two lines; errors are one per line (found by
    // fuzz/config_fuzzer.cc). Control characters are written as escapes.
    std::string text = "TOML syntax error: ";
    for (const char ch : description) {
      const auto c = static_cast<unsigned char>(ch);
      if (ch == '\n') {
        text += "\\n";
      } else if (ch == '\r') {
        text += "\\r";
      } else if (c < 0x20 || c == 0x7f) {
        AppendUnicodeEscape(c, &text);
      } else {
        text += ch;
      }
    }
    Error(where, std::move(text));
  }

 private:
  struct Located {
    Position where;
    std::string text;
  };

  void Error(Position where, std::string text) { errors_.push_back({where, std::move(text)}); }
  void Error(const toml::node& node, const std::string& path, std::string_view message) {
    failed_.insert(path);
    Error(PositionOf(node.source()), path + ": " + std::string(message));
  }
  void TypeError(const toml::node& node, const std::string& path, std::string_view expected) {
    Error(node, path, "expected " + std::string(expected) + ", got " + std::string(TomlTypeName(node)));
  }

  // Reports keys of `table` that are not in `known`, records the position of every key.
  void CheckKeys(const toml::table& table, std::string_view prefix, const std::string_view* known,
                 std::size_t count);
  // The table named `key` of `parent`, or null (absent, or not a table: reported).
  const toml::table* SubTable(const toml::table& parent, std::string_view prefix,
                              std::string_view key);

  void LoadInput(const toml::table& t, InputConfig* in);
  void LoadLabels(const toml::table& t, LabelsConfig* lb);
  void LoadTerrain(const toml::table& t, TerrainConfig* tr);
  void LoadFeatures(const toml::table& t, FeaturesConfig* ft);
  void LoadStats(const toml::table& t, StatsConfig* st);
  void LoadOutput(const toml::table& t, OutputConfig* out);

  // Scalar readers: `*out` is set only when the node has the right type; else an error.
  template <class T>
  void ReadTyped(const toml::table& t, std::string_view prefix, std::string_view key,
                 std::string_view expected, T* out);
  void ReadNumber(const toml::table& t, std::string_view prefix, std::string_view key,
                  const char* unit, double* out);
  void ReadOptionalNumber(const toml::table& t, std::string_view prefix, std::string_view key,
                          const char* unit, std::optional<double>* out);
  // An integer; one outside [lo, hi] that does not fit an int is reported here, the others by
  // the range checks.
  void ReadInt(const toml::table& t, std::string_view prefix, std::string_view key,
               std::int64_t lo, std::int64_t hi, int* out);
  void ReadInt64(const toml::table& t, std::string_view prefix, std::string_view key,
                 std::int64_t* out);
  void ReadSeed(const toml::table& t, std::string_view prefix, std::string_view key,
                std::uint64_t* out);
  void ReadBool(const toml::table& t, std::string_view prefix, std::string_view key, bool* out);
  // A non-empty-checked string; `path_like` resolves it against the base directory.
  void ReadString(const toml::table& t, std::string_view prefix, std::string_view key,
                  std::string_view expected, bool path_like, std::string* out);
  void ReadPathList(const toml::table& t, std::string_view prefix, std::string_view key,
                    std::string_view element, std::vector<std::string>* out);
  template <class E, std::size_t N>
  void ReadEnum(const toml::table& t, std::string_view prefix, std::string_view key,
                const std::array<EnumName<E>, N>& names, E* out);
  template <class E, std::size_t N>
  bool ParseEnum(const toml::node& node, const std::string& path,
                 const std::array<EnumName<E>, N>& names, std::string_view allowed_prefix, E* out);

  Position Lookup(const Issue& issue) const;

  std::string_view source_;
  std::string base_;
  std::vector<Located> errors_;
  std::map<std::string, Position> positions_;  // key path -> position of its value
  std::set<std::string> failed_;               // key paths already reported while parsing
  bool syntax_error_ = false;
};

void Loader::CheckKeys(const toml::table& table, std::string_view prefix,
                       const std::string_view* known, std::size_t count) {
  for (auto&& [key, node] : table) {
    const std::string_view name = key.str();
    const std::string path = KeyPath(prefix, name);
    positions_.emplace(path, PositionOf(node.source()));
    if (std::find(known, known + count, name) != known + count) continue;
    std::string message = path + ": unknown key";
    // A key of another table ("fps" under [labels]) is a misplaced key, not a typo.
    const bool top_level = std::count(prefix.begin(), prefix.end(), '.') == 0;
    const std::string other = top_level ? OtherTableFor(name, prefix) : std::string();
    const std::string_view nearest = NearestKey(name, known, count);
    if (!other.empty()) {
      message += "; did you mean '" + other + "'?";
    } else if (!nearest.empty()) {
      message += "; did you mean '" + std::string(nearest) + "'?";
    }
    failed_.insert(path);
    Error(PositionOf(key.source()), std::move(message));
  }
}

const toml::table* Loader::SubTable(const toml::table& parent, std::string_view prefix,
                                    std::string_view key) {
  const toml::node* node = parent.get(key);
  if (node == nullptr) return nullptr;
  const toml::table* table = node->as_table();
  if (table == nullptr) TypeError(*node, KeyPath(prefix, key), "a table");
  return table;
}

void Loader::ReadNumber(const toml::table& t, std::string_view prefix, std::string_view key,
                        const char* unit, double* out) {
  const toml::node* node = t.get(key);
  if (node == nullptr) return;
  if (const auto* f = node->as_floating_point()) {
    *out = f->get();
  } else if (const auto* i = node->as_integer()) {
    *out = static_cast<double>(i->get());
  } else {
    std::string expected = "a number";
    if (*unit != '\0') expected = expected + " (" + unit + ")";
    TypeError(*node, KeyPath(prefix, key), expected);
  }
}

void Loader::ReadOptionalNumber(const toml::table& t, std::string_view prefix,
                                std::string_view key, const char* unit,
                                std::optional<double>* out) {
  if (t.get(key) == nullptr) return;
  double v = 0.0;
  const std::size_t before = errors_.size();
  ReadNumber(t, prefix, key, unit, &v);
  if (errors_.size() == before) *out = v;
}

template <class T>
void Loader::ReadTyped(const toml::table& t, std::string_view prefix, std::string_view key,
                       std::string_view expected, T* out) {
  const toml::node* node = t.get(key);
  if (node == nullptr) return;
  if (const auto* v = node->as<T>()) {
    *out = v->get();
  } else {
    TypeError(*node, KeyPath(prefix, key), expected);
  }
}

void Loader::ReadInt64(const toml::table& t, std::string_view prefix, std::string_view key,
                       std::int64_t* out) {
  ReadTyped(t, prefix, key, "an integer", out);
}

void Loader::ReadInt(const toml::table& t, std::string_view prefix, std::string_view key,
                     std::int64_t lo, std::int64_t hi, int* out) {
  const toml::node* node = t.get(key);
  if (node == nullptr) return;
  std::int64_t v = *out;
  const std::size_t before = errors_.size();
  ReadInt64(t, prefix, key, &v);
  if (errors_.size() != before) return;
  if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
    Issues issues;
    CheckIntRange(&issues, KeyPath(prefix, key), v, lo, hi);
    Error(*node, KeyPath(prefix, key), issues.list().front().message);
    return;
  }
  *out = static_cast<int>(v);
}

void Loader::ReadSeed(const toml::table& t, std::string_view prefix, std::string_view key,
                      std::uint64_t* out) {
  const toml::node* node = t.get(key);
  if (node == nullptr) return;
  const auto* i = node->as_integer();
  if (i == nullptr) {
    TypeError(*node, KeyPath(prefix, key), "an integer");
  } else if (i->get() < 0) {
    Error(*node, KeyPath(prefix, key), "expected an integer in [0, 2^63), got " + std::to_string(i->get()));
  } else {
    *out = static_cast<std::uint64_t>(i->get());
  }
}

void Loader::ReadBool(const toml::table& t, std::string_view prefix, std::string_view key,
                      bool* out) {
  ReadTyped(t, prefix, key, "a boolean (true or false)", out);
}

void Loader::ReadString(const toml::table& t, std::string_view prefix, std::string_view key,
                        std::string_view expected, bool path_like, std::string* out) {
  const toml::node* node = t.get(key);
  if (node == nullptr) return;
  const auto* s = node->as_string();
  if (s == nullptr) {
    TypeError(*node, KeyPath(prefix, key), expected);
    return;
  }
  *out = path_like ? ResolvePath(base_, s->get()) : s->get();
}

void Loader::ReadPathList(const toml::table& t, std::string_view prefix, std::string_view key,
                          std::string_view element, std::vector<std::string>* out) {
  const toml::node* node = t.get(key);
  if (node == nullptr) return;
  const std::string path = KeyPath(prefix, key);
  const std::string expected = "an array of " + std::string(element) + "s";
  if (const auto* s = node->as_string()) {  // a single glob is a list of one
    out->assign(1, ResolvePath(base_, s->get()));
    return;
  }
  const toml::array* array = node->as_array();
  if (array == nullptr) {
    TypeError(*node, path, expected);
    return;
  }
  out->clear();
  for (std::size_t i = 0; i < array->size(); ++i) {
    const toml::node& item = *array->get(i);
    const std::string item_path = IndexPath(path, i);
    positions_.emplace(item_path, PositionOf(item.source()));
    if (const auto* s = item.as_string()) {
      out->push_back(ResolvePath(base_, s->get()));
    } else {
      failed_.insert(path);
      TypeError(item, item_path, "a string (" + std::string(element) + ")");
    }
  }
}

template <class E, std::size_t N>
bool Loader::ParseEnum(const toml::node& node, const std::string& path,
                       const std::array<EnumName<E>, N>& names, std::string_view allowed_prefix,
                       E* out) {
  const std::string expected = std::string(allowed_prefix) + "one of " + AllowedList(names);
  const auto* s = node.as_string();
  if (s == nullptr) {
    TypeError(node, path, expected);
    return false;
  }
  for (const auto& n : names) {
    if (n.name == s->get()) {
      *out = n.value;
      return true;
    }
  }
  Error(node, path, "expected " + expected + ", got " + TomlString(s->get()));
  return false;
}

template <class E, std::size_t N>
void Loader::ReadEnum(const toml::table& t, std::string_view prefix, std::string_view key,
                      const std::array<EnumName<E>, N>& names, E* out) {
  const toml::node* node = t.get(key);
  if (node == nullptr) return;
  ParseEnum(*node, KeyPath(prefix, key), names, "", out);
}

void Loader::LoadInput(const toml::table& t, InputConfig* in) {
  CheckKeys(t, "input", kInputKeys.data(), kInputKeys.size());
  const toml::node* files = t.get("files");
  if (files == nullptr) {
    failed_.insert("input.files");
    Error(PositionOf(t.source()),
          "input.files: required key is missing; expected an array of globs, e.g. files = "
          "[\"captures/*.bvh\"]");
  } else if (const auto* array = files->as_array(); array != nullptr && array->empty()) {
    Error(*files, "input.files", "expected at least one glob, e.g. files = [\"captures/*.bvh\"]");
  } else {
    ReadPathList(t, "input", "files", "glob", &in->files);
  }
  if (const toml::node* profile = t.get("profile")) {
    const auto* s = profile->as_string();
    if (s == nullptr) {
      TypeError(*profile, "input.profile", "\"auto\" or a path to a profile TOML");
    } else {
      in->profile = s->get() == "auto" ? s->get() : ResolvePath(base_, s->get());
    }
  }
  if (const toml::node* scale = t.get("scale")) {
    static constexpr std::string_view kExpected = "\"auto\" or a number > 0 (file units -> metres)";
    if (const auto* s = scale->as_string()) {
      if (s->get() == "auto") {
        in->scale.reset();
      } else {
        Error(*scale, "input.scale",
              "expected " + std::string(kExpected) + ", got " + TomlString(s->get()));
      }
    } else if (const auto* f = scale->as_floating_point()) {
      in->scale = f->get();
    } else if (const auto* i = scale->as_integer()) {
      in->scale = static_cast<double>(i->get());
    } else {
      TypeError(*scale, "input.scale", kExpected);
    }
  }
  ReadEnum(t, "input", "up", kUpAxes, &in->up);
  ReadNumber(t, "input", "fps", "frames/s", &in->fps);
  ReadBool(t, "input", "mirror", &in->mirror);
}

void Loader::LoadLabels(const toml::table& t, LabelsConfig* lb) {
  CheckKeys(t, "labels", kLabelsKeys.data(), kLabelsKeys.size());
  ReadNumber(t, "labels", "contact_velocity", "m/s", &lb->contact_velocity_mps);
  ReadNumber(t, "labels", "contact_height", "m", &lb->contact_height_m);
  ReadOptionalNumber(t, "labels", "contact_velocity_toe", "m/s", &lb->contact_velocity_toe_mps);
  ReadOptionalNumber(t, "labels", "contact_height_toe", "m", &lb->contact_height_toe_m);
  ReadNumber(t, "labels", "hysteresis", "ratio", &lb->hysteresis);
  ReadNumber(t, "labels", "min_contact_s", "s", &lb->min_contact_s);
  ReadNumber(t, "labels", "min_gap_s", "s", &lb->min_gap_s);
  if (const toml::node* gait = t.get("gait")) {
    const auto* s = gait->as_string();
    if (s != nullptr && s->get() == "auto") {
      lb->gait.reset();
    } else {
      GaitClass g = GaitClass::kWalk;
      if (ParseEnum(*gait, "labels.gait", kGaits, "\"auto\" or ", &g)) lb->gait = g;
    }
  }
  if (const toml::table* overrides = SubTable(t, "labels", "gait_overrides")) {
    lb->gait_overrides.clear();
    for (auto&& [key, node] : *overrides) {
      const std::string pattern(key.str());
      const std::string resolved =
          pattern.find('/') == std::string::npos ? pattern : ResolvePath(base_, pattern);
      const std::string path = KeyPath("labels.gait_overrides", resolved);
      positions_.emplace(path, PositionOf(key.source()));
      GaitClass g = GaitClass::kWalk;
      if (ParseEnum(node, KeyPath("labels.gait_overrides", pattern), kGaits, "", &g)) {
        lb->gait_overrides.push_back({resolved, g});
      }
    }
    std::stable_sort(lb->gait_overrides.begin(), lb->gait_overrides.end(),
                     [](const GaitOverride& a, const GaitOverride& b) { return a.pattern < b.pattern; });
  }
}

void Loader::LoadTerrain(const toml::table& t, TerrainConfig* tr) {
  CheckKeys(t, "terrain", kTerrainKeys.data(), kTerrainKeys.size());
  ReadEnum(t, "terrain", "mode", kTerrainModes, &tr->mode);
  ReadPathList(t, "terrain", "sources", "path", &tr->sources);
  ReadInt(t, "terrain", "variants", 1, kMaxVariants, &tr->variants);
  ReadInt(t, "terrain", "patch_count", 1, kMaxPatchCount, &tr->patch_count);
  ReadNumber(t, "terrain", "patch_size_m", "m", &tr->patch_size_m);
  ReadSeed(t, "terrain", "seed", &tr->seed);
  ReadNumber(t, "terrain", "flat_threshold_m", "m", &tr->flat_threshold_m);
  ReadNumber(t, "terrain", "cell_m", "m", &tr->cell_m);
  ReadNumber(t, "terrain", "height_scale", "m", &tr->height_scale);
  ReadInt(t, "terrain", "generated", 1, 1000, &tr->generated);
}

void Loader::LoadFeatures(const toml::table& t, FeaturesConfig* ft) {
  CheckKeys(t, "features", kFeaturesKeys.data(), kFeaturesKeys.size());
  ReadEnum(t, "features", "layout", kLayouts, &ft->layout);
  if (const toml::node* node = t.get("past_frames")) {
    const toml::array* array = node->as_array();
    if (array == nullptr) {
      TypeError(*node, "features.past_frames", "an array of frame offsets, e.g. [1, 10, 20, 30, 40]");
    } else {
      std::vector<int> frames;
      bool ok = true;
      for (std::size_t i = 0; i < array->size(); ++i) {
        const toml::node& item = *array->get(i);
        const std::string path = IndexPath("features.past_frames", i);
        positions_.emplace(path, PositionOf(item.source()));
        if (const auto* v = item.as_integer()) {
          if (v->get() < 1 || v->get() > kMaxPastFrame) {
            Issues issues;
            CheckIntRange(&issues, path, v->get(), 1, kMaxPastFrame);
            ok = false;
            Error(item, path, issues.list().front().message);
          } else {
            frames.push_back(static_cast<int>(v->get()));
          }
        } else {
          ok = false;
          TypeError(item, path, "an integer (frames)");
        }
      }
      if (ok) {
        ft->past_frames = std::move(frames);
      } else {
        failed_.insert("features.past_frames");
      }
    }
  }
  ReadEnum(t, "features", "rotation", kRotations, &ft->rotation);
  ReadEnum(t, "features", "past_relative_to", kPastFrames, &ft->past_relative_to);
}

void Loader::LoadStats(const toml::table& t, StatsConfig* st) {
  CheckKeys(t, "stats", kStatsKeys.data(), kStatsKeys.size());
  ReadEnum(t, "stats", "std_mode", kStdModes, &st->std_mode);
  ReadNumber(t, "stats", "joint_weight", "", &st->joint_weight);
  ReadNumber(t, "stats", "other_weight", "", &st->other_weight);
  ReadNumber(t, "stats", "min_std", "", &st->min_std);
  if (const toml::table* blocks = SubTable(t, "stats", "blocks")) {
    st->blocks.clear();
    for (auto&& [key, node] : *blocks) {
      const std::string path = KeyPath("stats.blocks", key.str());
      positions_.emplace(path, PositionOf(key.source()));
      const toml::table* block = node.as_table();
      if (block == nullptr) {
        TypeError(node, path, "a table with std_mode and/or weight");
        continue;
      }
      CheckKeys(*block, path, kBlockKeys.data(), kBlockKeys.size());
      BlockNormConfig b;
      b.block = std::string(key.str());
      if (const toml::node* mode = block->get("std_mode")) {
        StdMode m = StdMode::kBlockMean;
        if (ParseEnum(*mode, path + ".std_mode", kStdModes, "", &m)) b.std_mode = m;
      }
      ReadOptionalNumber(*block, path, "weight", "", &b.weight);
      st->blocks.push_back(std::move(b));
    }
    // toml++ keeps keys sorted already; sort anyway so the invariant does not hang on that.
    std::stable_sort(st->blocks.begin(), st->blocks.end(),
                     [](const BlockNormConfig& a, const BlockNormConfig& b) { return a.block < b.block; });
  }
}

void Loader::LoadOutput(const toml::table& t, OutputConfig* out) {
  CheckKeys(t, "output", kOutputKeys.data(), kOutputKeys.size());
  ReadString(t, "output", "dir", "a path", true, &out->dir);
  ReadString(t, "output", "work", "a path", true, &out->work);
  ReadInt64(t, "output", "shard_rows", &out->shard_rows);
  ReadInt64(t, "output", "chunk_rows", &out->chunk_rows);
  if (const toml::node* node = t.get("compression")) {
    if (const auto* b = node->as_boolean()) {
      out->compression_level = b->get() ? kCompressionLevelForTrue : 0;
    } else if (const auto* i = node->as_integer()) {
      if (i->get() < 0 || i->get() > 9) {
        Error(*node, "output.compression",
              "expected false, true or a gzip level in [0, 9], got " + std::to_string(i->get()));
      } else {
        out->compression_level = static_cast<int>(i->get());
      }
    } else {
      TypeError(*node, "output.compression", "false, true or a gzip level in [0, 9]");
    }
  }
  ReadBool(t, "output", "shuffle_rows", &out->shuffle_rows);
  ReadNumber(t, "output", "val_fraction", "", &out->val_fraction);
  ReadSeed(t, "output", "seed", &out->seed);
}

void Loader::Load(const toml::table& root, Config* c) {
  // Default paths are relative to the config file too.
  c->output.dir = ResolvePath(base_, c->output.dir);
  c->output.work = ResolvePath(base_, c->output.work);
  std::array<std::string_view, kTables.size()> names{};
  for (std::size_t i = 0; i < kTables.size(); ++i) names[i] = kTables[i].table;
  CheckKeys(root, "", names.data(), names.size());

  if (const toml::table* t = SubTable(root, "", "input")) {
    LoadInput(*t, &c->input);
  } else if (root.get("input") == nullptr) {
    failed_.insert("input.files");
    Error(Position{}, "input.files: required key is missing; expected an [input] table with "
                      "files = [\"captures/*.bvh\"]");
  } else {
    failed_.insert("input.files");  // [input] is not a table: already reported
  }
  if (const toml::table* t = SubTable(root, "", "labels")) LoadLabels(*t, &c->labels);
  if (const toml::table* t = SubTable(root, "", "terrain")) LoadTerrain(*t, &c->terrain);
  if (const toml::table* t = SubTable(root, "", "features")) LoadFeatures(*t, &c->features);
  if (const toml::table* t = SubTable(root, "", "stats")) LoadStats(*t, &c->stats);
  if (const toml::table* t = SubTable(root, "", "output")) LoadOutput(*t, &c->output);
}

Position Loader::Lookup(const Issue& issue) const {
  std::string path = issue.path;
  for (const std::string* candidate : std::array<const std::string*, 2>{&path, &issue.alt}) {
    if (const auto it = positions_.find(*candidate); it != positions_.end()) return it->second;
  }
  // "features.past_frames[3]" -> "features.past_frames" -> "features".
  for (;;) {
    const std::size_t cut = path.find_last_of(".[");
    if (cut == std::string::npos) break;
    path.resize(cut);
    if (const auto it = positions_.find(path); it != positions_.end()) return it->second;
  }
  return Position{};
}

Status Loader::Finish(const Config& c) {
  Issues issues;
  if (!syntax_error_) CheckRanges(c, &issues);
  for (const Issue& issue : issues.list()) {
    // A key whose parse already failed kept its default; do not report it twice.
    std::string base = issue.path;
    if (const std::size_t bracket = base.find('['); bracket != std::string::npos) base.resize(bracket);
    if (failed_.count(issue.path) != 0 || failed_.count(base) != 0) continue;
    Error(Lookup(issue), issue.path + ": " + issue.message);
  }
  if (errors_.empty()) return Status::Ok();
  std::stable_sort(errors_.begin(), errors_.end(), [](const Located& a, const Located& b) {
    return a.where.line != b.where.line ? a.where.line < b.where.line : a.where.column < b.where.column;
  });
  std::string text;
  for (const Located& e : errors_) {
    if (!text.empty()) text += '\n';
    text += Status::At(ErrorKind::kConfig, source_, e.where.line, e.where.column, e.text).message();
  }
  return Status::Error(ErrorKind::kConfig, std::move(text));
}

}  // namespace

Status LoadConfig(std::string_view text, std::string_view source_name, Config* out,
                  const std::string& base_dir) {
  *out = Config{};
  out->config_dir = base_dir;
  Loader loader(source_name, base_dir);
  try {
    const toml::table root = toml::parse(text, source_name);
    loader.Load(root, out);
  } catch (const toml::parse_error& e) {
    const toml::source_region& region = e.source();
    loader.SyntaxError({region.begin.line > 0 ? region.begin.line : 1u,
                        region.begin.column > 0 ? region.begin.column : 1u},
                       e.description());
  }
  return loader.Finish(*out);
}

Status LoadConfigFile(const std::string& path, Config* out) {
  std::string text;
  if (Status status = ReadFileInto(path, &text); !status.ok()) {
    return Status::Error(ErrorKind::kConfig, "cannot read config: " + status.message());
  }
  std::error_code ec;
  std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  if (ec) return Status::Error(ErrorKind::kConfig, path + ": cannot resolve the path: " + ec.message());
  std::string dir = absolute.lexically_normal().parent_path().string();
  if (dir.empty()) dir = "/";
  return LoadConfig(text, path, out, dir);
}
}  // namespace mocapforge::formats
