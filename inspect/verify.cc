#include "inspect/verify.h"

#include <cmath>
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <utility>

#include <nlohmann/json.hpp>

#include "features/gait.h"
#include "formats/file_io.h"
#include "formats/h5_file.h"
#include "formats/sha256.h"
#include "formats/json_access.h"
#include "pipeline/dataset_files.h"
#include "pipeline/dataset_split.h"

namespace mocapforge::inspect {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---- the layout JSON (docs/format.md) --------------------------------------------------------

struct BlockInfo {
  std::string name;
  int start = 0;
  int stop = 0;
};

struct LayoutInfo {
  std::string name;
  int x_dim = 0;
  int y_dim = 0;
  bool has_phase = false;
  std::vector<BlockInfo> x, y;
};

// Checks one side's block list; "" when it is consistent, else what is wrong.
std::string ParseBlocks(const json& list, const char* side, int dim, std::vector<BlockInfo>* out) {
  if (!list.is_array() || list.empty()) return std::string("\"") + side + "\" is not a non-empty list of blocks";
  std::set<std::string> names;
  int next = 0;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const json& b = list[k];
    const std::string where = std::string(side) + "[" + std::to_string(k) + "]";
    BlockInfo info;
    std::int64_t start = 0, stop = 0;
    if (!formats::GetString(b, "name", &info.name) || info.name.empty()) return where + " has no name";
    if (!names.insert(info.name).second) return where + ": block name '" + info.name + "' appears twice";
    if (!formats::GetInt(b, "start", &start) || !formats::GetInt(b, "stop", &stop)) return where + " (" + info.name + ") has no integer start/stop";
    if (start != next) {
      return where + " (" + info.name + ") starts at " + std::to_string(start) + ", expected " +
             std::to_string(next) + " (blocks are contiguous, in order)";
    }
    if (stop <= start) return where + " (" + info.name + ") is empty: stop " + std::to_string(stop) + " <= start";
    const json* shape = formats::Field(b, "shape");
    if (shape == nullptr || !shape->is_array() || shape->empty()) return where + " (" + info.name + ") has no shape";
    std::int64_t product = 1;
    int last = 0;
    for (const json& d : *shape) {
      if (!d.is_number_integer() || d.get<std::int64_t>() < 1) return where + " (" + info.name + ") has a shape entry that is not a positive integer";
      product *= d.get<std::int64_t>();
      last = d.get<int>();
    }
    if (product != stop - start) {
      return where + " (" + info.name + "): shape " + shape->dump() + " has " + std::to_string(product) +
             " values for " + std::to_string(stop - start) + " columns";
    }
    std::string norm;
    if (!formats::GetString(b, "norm", &norm) || (norm != "joint" && norm != "other")) {
      return where + " (" + info.name + "): norm is not \"joint\" or \"other\"";
    }
    const json* groups = formats::Field(b, "channel_groups");
    if (groups == nullptr || !groups->is_array()) return where + " (" + info.name + ") has no channel_groups list";
    for (const json& g : *groups) {
      if (!g.is_array()) return where + " (" + info.name + "): a channel group is not a list";
      for (const json& c : g) {
        if (!c.is_number_integer() || c.get<std::int64_t>() < 0 || c.get<std::int64_t>() >= last) {
          return where + " (" + info.name + "): channel group index " + c.dump() + " is outside the last axis [0, " +
                 std::to_string(last) + ")";
        }
      }
    }
    info.start = static_cast<int>(start);
    info.stop = static_cast<int>(stop);
    next = info.stop;
    out->push_back(std::move(info));
  }
  if (next != dim) {
    return std::string("the ") + side + " blocks end at column " + std::to_string(next) + ", but " + side +
           "_dim is " + std::to_string(dim);
  }
  return "";
}

std::string ParseLayout(const std::string& text, LayoutInfo* layout) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return "is not valid JSON";
  if (!j.is_object()) return "is not a JSON object";
  std::int64_t x_dim = 0, y_dim = 0;
  if (!formats::GetString(j, "name", &layout->name)) return "has no name";
  if (!formats::GetInt(j, "x_dim", &x_dim) || x_dim < 1) return "has no positive integer x_dim";
  if (!formats::GetInt(j, "y_dim", &y_dim) || y_dim < 1) return "has no positive integer y_dim";
  const json* phase = formats::Field(j, "has_phase");
  if (phase == nullptr || !phase->is_boolean()) return "has no boolean has_phase";
  layout->x_dim = static_cast<int>(x_dim);
  layout->y_dim = static_cast<int>(y_dim);
  layout->has_phase = phase->get<bool>();
  const json* x = formats::Field(j, "x");
  const json* y = formats::Field(j, "y");
  if (x == nullptr || y == nullptr) return "has no x or y block list";
  if (std::string e = ParseBlocks(*x, "x", layout->x_dim, &layout->x); !e.empty()) return e;
  if (std::string e = ParseBlocks(*y, "y", layout->y_dim, &layout->y); !e.empty()) return e;
  return "";
}

std::string BlockOf(const std::vector<BlockInfo>& blocks, int column) {
  for (const BlockInfo& b : blocks) {
    if (column >= b.start && column < b.stop) return b.name;
  }
  return "?";
}

// ---- the clips table -------------------------------------------------------------------------

struct ClipInfo {
  std::string name;
  std::int64_t frames = 0;
  bool has_mirrored = false;
  bool mirrored = false;
  std::string split;  // "" when the table does not say
};

std::string ParseClips(const std::string& text, std::vector<ClipInfo>* clips) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return "is not valid JSON";
  if (!j.is_array()) return "is not a JSON list";
  for (std::size_t k = 0; k < j.size(); ++k) {
    const json& c = j[k];
    const std::string where = "entry " + std::to_string(k);
    std::int64_t id = -1;
    std::string text_value;
    if (!c.is_object()) return where + " is not an object";
    if (!formats::GetInt(c, "id", &id) || id != static_cast<std::int64_t>(k)) return where + " has id " + (formats::Field(c, "id") ? formats::Field(c, "id")->dump() : "(none)") + ", expected " + std::to_string(k);
    if (!formats::GetString(c, "path", &text_value)) return where + " has no path";
    if (!formats::GetString(c, "sha256", &text_value)) return where + " has no sha256";
    const json* fps = formats::Field(c, "fps");
    if (fps == nullptr || !fps->is_number() || !(fps->get<double>() > 0.0)) return where + " has no positive fps";
    ClipInfo info;
    if (!formats::GetInt(c, "frames", &info.frames) || info.frames < 0) return where + " has no frame count";
    (void)formats::GetString(c, "name", &info.name);
    (void)formats::GetString(c, "split", &info.split);
    if (const json* m = formats::Field(c, "mirrored"); m != nullptr && m->is_boolean()) {
      info.has_mirrored = true;
      info.mirrored = m->get<bool>();
    }
    clips->push_back(std::move(info));
  }
  return "";
}

// ---- the checks ------------------------------------------------------------------------------

// Mismatches between two float arrays of the same size, bit for bit; first index in *first.
std::size_t CountDifferences(const std::vector<float>& a, const std::vector<float>& b, std::size_t* first) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof(float)) != 0) {
      if (n++ == 0) *first = i;
    }
  }
  return n;
}

std::string Shape(const std::vector<std::uint64_t>& dims) {
  std::string s = "[";
  for (std::size_t i = 0; i < dims.size(); ++i) {
    if (i > 0) s += ',';
    s += std::to_string(dims[i]);
  }
  return s + "]";
}

class Verifier {
 public:
  explicit Verifier(std::string dir) : dir_(std::move(dir)) {
    while (dir_.size() > 1 && dir_.back() == '/') dir_.pop_back();
  }

  VerifyResult Run() {
    std::error_code ec;
    if (!fs::is_directory(dir_, ec)) {
      Problem(dir_, "not a directory");
      return std::move(result_);
    }
    if (!ReadManifest()) return std::move(result_);
    CheckFiles();
    CheckStats();
    for (const pipeline::ShardInfo& s : shards_) CheckShard(s);
    CheckSplitRule();
    return std::move(result_);
  }

 private:
  std::string PathOf(const std::string& name) const { return dir_ + "/" + name; }
  void Problem(const std::string& file, std::string what) { result_.problems.push_back({file, std::move(what)}); }

  // manifest.json: format, version, shard list, stats, layout, totals.
  bool ReadManifest() {
    const std::string path = PathOf("manifest.json");
    std::error_code ec;
    if (!fs::exists(path, ec)) {
      std::set<std::string> part_dirs;  // sorted
      for (const fs::directory_entry& e : fs::directory_iterator(dir_, ec)) {
        const std::string name = e.path().filename().string();
        if (e.is_directory() && name.rfind("part-", 0) == 0) part_dirs.insert(name);
      }
      std::string parts;
      for (const std::string& name : part_dirs) parts += (parts.empty() ? "" : ", ") + name;
      if (!parts.empty()) {
        Problem(path, "missing: this is the directory of a partitioned build; verify each partition's directory (" +
                          parts + ")");
      } else {
        Problem(path, "missing: the dataset is incomplete (a build was interrupted or failed) or this is not a "
                      "dataset directory");
      }
      return false;
    }
    pipeline::Manifest m;
    std::vector<std::string> problems;
    const bool usable = pipeline::ReadManifest(path, &m, &problems);
    for (std::string& p : problems) Problem(path, std::move(p));
    if (!usable) return false;
    manifest_x_dim_ = m.x_dim;
    manifest_y_dim_ = m.y_dim;
    manifest_layout_name_ = m.layout_name;
    stats_name_ = m.stats_name;
    stats_sha_ = m.stats_sha256;
    std::int64_t train_rows = 0, val_rows = 0;
    for (const pipeline::ShardInfo& s : m.shards) {
      if (s.rows > 0) (s.split == "val" ? val_rows : train_rows) += s.rows;
      result_.rows += std::max<std::int64_t>(0, s.rows);
    }
    shards_ = std::move(m.shards);
    result_.shards = static_cast<int>(m.shard_entries);
    if (m.totals_read) {
      if (m.train_rows != train_rows) Problem(path, "totals.train_rows is " + std::to_string(m.train_rows) + ", the train shards hold " + std::to_string(train_rows));
      if (m.val_rows != val_rows) Problem(path, "totals.val_rows is " + std::to_string(m.val_rows) + ", the val shards hold " + std::to_string(val_rows));
      if (m.total_shards != m.shard_entries) {
        Problem(path, "totals.shards is " + std::to_string(m.total_shards) + ", the list has " + std::to_string(m.shard_entries));
      }
    }
    return true;
  }

  // Each listed shard exists with its size and sha256; no unlisted shard; report.json parses.
  void CheckFiles() {
    std::set<std::string> listed;
    for (const pipeline::ShardInfo& s : shards_) {
      listed.insert(s.name);
      const std::string path = PathOf(s.name);
      std::error_code ec;
      if (!fs::is_regular_file(path, ec)) {
        Problem(path, "missing (listed in the manifest)");
        continue;
      }
      const std::uint64_t bytes = fs::file_size(path, ec);
      if (s.bytes >= 0 && bytes != static_cast<std::uint64_t>(s.bytes)) {
        Problem(path, "is " + std::to_string(bytes) + " bytes, the manifest says " + std::to_string(s.bytes) +
                          " (truncated or replaced)");
        continue;  // the sha256 cannot match either
      }
      std::string sha;
      if (Status st = formats::Sha256File(path, &sha); !st.ok()) {
        Problem(path, "cannot be read: " + st.message());
      } else if (!s.sha256.empty() && sha != s.sha256) {
        Problem(path, "sha256 is " + sha + ", the manifest says " + s.sha256 + " (the file was modified)");
      }
    }
    std::error_code ec;
    std::set<std::string> unlisted;
    for (const fs::directory_entry& e : fs::directory_iterator(dir_, ec)) {
      const std::string name = e.path().filename().string();
      if (pipeline::LooksLikeShard(name) && !listed.count(name)) unlisted.insert(name);
    }
    for (const std::string& name : unlisted) {
      Problem(PathOf(name), "is not listed in the manifest (a shard of another build?)");
    }
    const std::string report = PathOf("report.json");
    std::string text;
    if (!formats::ReadFileInto(report, &text).ok()) {
      Problem(report, "missing or unreadable");
    } else if (const json r = json::parse(text, nullptr, false); r.is_discarded() || !r.is_object()) {
      Problem(report, "is not a JSON object");
    }
  }

  // stats.h5: exists with the manifest's sha256 and reads as statistics.
  void CheckStats() {
    if (stats_name_.empty()) return;
    stats_path_ = PathOf(stats_name_);
    std::error_code ec;
    if (!fs::is_regular_file(stats_path_, ec)) {
      Problem(stats_path_, "missing (named in the manifest)");
      return;
    }
    std::string sha;
    if (Status st = formats::Sha256File(stats_path_, &sha); !st.ok()) {
      Problem(stats_path_, "cannot be read: " + st.message());
      return;
    }
    if (sha != stats_sha_) {
      Problem(stats_path_, "sha256 is " + sha + ", the manifest says " + stats_sha_ + " (the file was modified)");
    }
    if (Status st = pipeline::ReadStatsFile(stats_path_, &stats_); !st.ok()) {
      Problem(stats_path_, "not readable as statistics: " + st.message());
      return;
    }
    have_stats_ = true;
  }

  // The root attributes format, format_version, config and version.
  void CheckRootAttributes(const std::string& path, const formats::H5Reader& r) {
    std::string format, config_text, version;
    std::vector<std::int32_t> format_version;
    if (!r.GetAttribute("/", "format", &format).ok() || format != "mocapforge-shard") {
      Problem(path, "attribute format is '" + format + "', expected 'mocapforge-shard'");
    }
    if (!r.GetAttribute("/", "format_version", &format_version).ok() || format_version.size() != 1 ||
        format_version[0] != pipeline::kShardFormatVersion) {
      Problem(path, "attribute format_version is missing or not " + std::to_string(pipeline::kShardFormatVersion));
    }
    if (!r.GetAttribute("/", "config", &config_text).ok() || config_text.empty()) {
      Problem(path, "attribute config (the effective config TOML) is missing or empty");
    }
    if (!r.GetAttribute("/", "version", &version).ok() || version.empty()) {
      Problem(path, "attribute version is missing or empty");
    }
  }

  // The layout attribute, against the manifest and the other shards; false when it is unusable.
  bool CheckLayoutAttribute(const std::string& path, const pipeline::ShardInfo& entry, const formats::H5Reader& r,
                            LayoutInfo* layout) {
    std::string layout_text;
    if (!r.GetAttribute("/", "layout", &layout_text).ok()) {
      Problem(path, "attribute layout is missing");
      return false;
    }
    if (std::string e = ParseLayout(layout_text, layout); !e.empty()) {
      Problem(path, "attribute layout " + e);
      return false;
    }
    if (manifest_x_dim_ >= 0 && (layout->x_dim != manifest_x_dim_ || layout->y_dim != manifest_y_dim_)) {
      Problem(path, "layout has x_dim " + std::to_string(layout->x_dim) + ", y_dim " + std::to_string(layout->y_dim) +
                        "; the manifest says " + std::to_string(manifest_x_dim_) + ", " + std::to_string(manifest_y_dim_));
    }
    if (!manifest_layout_name_.empty() && layout->name != manifest_layout_name_) {
      Problem(path, "layout is '" + layout->name + "', the manifest says '" + manifest_layout_name_ + "'");
    }
    if (first_layout_.empty()) {
      first_layout_ = layout_text;
      first_layout_shard_ = entry.name;
      if (have_stats_ && json::parse(stats_.layout_json, nullptr, false) != json::parse(layout_text, nullptr, false)) {
        Problem(stats_path_, "its layout attribute differs from " + entry.name + "'s");
      }
    } else if (layout_text != first_layout_) {
      Problem(path, "layout differs from " + first_layout_shard_ + "'s (one dataset has one layout)");
    }
    return true;
  }

  // The clips table attribute, against the other shards'; false when it is unusable.
  bool CheckClipsAttribute(const std::string& path, const pipeline::ShardInfo& entry, const formats::H5Reader& r,
                           std::vector<ClipInfo>* clips) {
    std::string clips_text;
    if (!r.GetAttribute("/", "clips", &clips_text).ok()) {
      Problem(path, "attribute clips is missing");
      return false;
    }
    if (std::string e = ParseClips(clips_text, clips); !e.empty()) {
      Problem(path, "attribute clips " + e);
      return false;
    }
    if (first_clips_.empty()) {
      first_clips_ = clips_text;
      first_clips_shard_ = entry.name;
      clips_ = *clips;
    } else if (clips_text != first_clips_) {
      Problem(path, "clips table differs from " + first_clips_shard_ + "'s");
    }
    return true;
  }

  // Whether dataset `name` exists and has a shape (*dims); else a problem.
  bool ShapeOf(const std::string& path, const formats::H5Reader& r, const std::string& name,
               std::vector<std::uint64_t>* dims) {
    if (!r.Exists(name)) {
      Problem(path, "dataset " + name + " is missing");
      return false;
    }
    if (Status st = r.Shape(name, dims); !st.ok()) {
      Problem(path, "dataset " + name + ": " + st.message());
      return false;
    }
    return true;
  }

  // Which of a shard's datasets have the expected shape.
  struct ShardShapes {
    std::int64_t n = -1;  // the shard's rows, from /X (else the manifest's)
    std::int64_t x_dim = -1, y_dim = -1;
    bool x_ok = false, y_ok = false, p_ok = false;
    std::map<std::string, bool> per_row_ok;
  };

  ShardShapes CheckShapes(const std::string& path, const pipeline::ShardInfo& entry, const formats::H5Reader& r,
                          const LayoutInfo* layout) {
    ShardShapes out;
    const bool layout_ok = layout != nullptr;
    const std::int64_t rows_expected = entry.rows;
    std::int64_t& n = out.n;
    std::vector<std::uint64_t> dims;
    const std::int64_t x_dim = out.x_dim = layout_ok ? layout->x_dim : manifest_x_dim_;
    const std::int64_t y_dim = out.y_dim = layout_ok ? layout->y_dim : manifest_y_dim_;
    bool &x_ok = out.x_ok, &y_ok = out.y_ok, &p_ok = out.p_ok;
    if (ShapeOf(path, r, "/X", &dims)) {
      if (dims.size() != 2 || (x_dim >= 0 && dims[1] != static_cast<std::uint64_t>(x_dim))) {
        Problem(path, "/X has shape " + Shape(dims) + ", expected [N," + std::to_string(x_dim) + "]");
      } else {
        n = static_cast<std::int64_t>(dims[0]);
        x_ok = true;
      }
    }
    if (n >= 0 && rows_expected >= 0 && n != rows_expected) {
      Problem(path, "has " + std::to_string(n) + " rows, the manifest says " + std::to_string(rows_expected));
    }
    if (n < 0) n = rows_expected;
    const std::string nn = std::to_string(n);
    if (ShapeOf(path, r, "/Y", &dims)) {
      if (dims.size() != 2 || static_cast<std::int64_t>(dims[0]) != n ||
          (y_dim >= 0 && dims[1] != static_cast<std::uint64_t>(y_dim))) {
        Problem(path, "/Y has shape " + Shape(dims) + ", expected [" + nn + "," + std::to_string(y_dim) + "]");
      } else {
        y_ok = true;
      }
    }
    if (layout_ok && layout->has_phase) {
      if (ShapeOf(path, r, "/P", &dims)) {
        if (dims.size() != 1 || static_cast<std::int64_t>(dims[0]) != n) {
          Problem(path, "/P has shape " + Shape(dims) + ", expected [" + nn + "]");
        } else {
          p_ok = true;
        }
      }
    } else if (layout_ok && r.Exists("/P")) {
      Problem(path, "/P is present but the layout has no phase (has_phase false)");
    }
    std::map<std::string, bool>& per_row_ok = out.per_row_ok;
    for (const char* name : {"/clip", "/frame", "/mirrored", "/gait", "/terrain"}) {
      per_row_ok[name] = false;
      if (!ShapeOf(path, r, name, &dims)) continue;
      if (dims.size() != 1 || static_cast<std::int64_t>(dims[0]) != n) {
        Problem(path, std::string(name) + " has shape " + Shape(dims) + ", expected [" + nn + "]");
      } else {
        per_row_ok[name] = true;
      }
    }
    return out;
  }

  // /norm against stats.h5, bit for bit.
  void CheckNorm(const std::string& path, const formats::H5Reader& r, std::int64_t x_dim, std::int64_t y_dim) {
    std::vector<std::uint64_t> dims;
    struct NormSide {
      const char* mean;
      const char* std;
      std::int64_t dim;
      const char* stats_group;
      const std::vector<float>* stats_mean;
      const std::vector<float>* stats_std;
    };
    const NormSide sides[] = {
        {"/norm/X_mean", "/norm/X_std", x_dim, "/X", &stats_.norm_x.mean, &stats_.norm_x.std},
        {"/norm/Y_mean", "/norm/Y_std", y_dim, "/Y", &stats_.norm_y.mean, &stats_.norm_y.std}};
    for (const NormSide& side : sides) {
      for (const bool is_std : {false, true}) {
        const std::string name = is_std ? side.std : side.mean;
        if (!ShapeOf(path, r, name, &dims)) continue;
        if (dims.size() != 1 || (side.dim >= 0 && dims[0] != static_cast<std::uint64_t>(side.dim))) {
          Problem(path, name + " has shape " + Shape(dims) + ", expected [" + std::to_string(side.dim) + "]");
          continue;
        }
        std::vector<float> values;
        if (Status st = r.ReadFloat32(name, &values, &dims); !st.ok()) {
          Problem(path, "dataset " + name + ": " + st.message());
          continue;
        }
        const std::string stats_name = std::string(side.stats_group) + (is_std ? "/std" : "/mean_used");
        if (is_std) {
          for (std::size_t c = 0; c < values.size(); ++c) {
            if (!(std::isfinite(values[c]) && values[c] > 0.0f)) {
              Problem(path, name + "[" + std::to_string(c) + "] is " + std::to_string(values[c]) +
                                ", expected a positive finite std");
              break;
            }
          }
        }
        if (!have_stats_) continue;
        const std::vector<float>& expected = is_std ? *side.stats_std : *side.stats_mean;
        if (expected.size() != values.size()) {
          Problem(path, name + " has " + std::to_string(values.size()) + " values, " + stats_name_ + " " + stats_name +
                            " has " + std::to_string(expected.size()));
          continue;
        }
        std::size_t first = 0;
        if (const std::size_t d = CountDifferences(values, expected, &first); d > 0) {
          Problem(path, name + " differs from " + stats_name_ + " " + stats_name + " in " + std::to_string(d) + " of " +
                            std::to_string(values.size()) + " columns, first column " + std::to_string(first) + " (" +
                            std::to_string(values[first]) + " vs " + std::to_string(expected[first]) + ")");
        }
      }
    }
  }

  // No NaN or Inf in dataset `name` (X, Y or P); `blocks` name the column's block.
  void CheckFinite(const std::string& path, const formats::H5Reader& r, const std::string& name,
                   const std::vector<BlockInfo>* blocks) {
    std::vector<std::uint64_t> dims;
    std::vector<float> values;
    if (Status st = r.ReadFloat32(name, &values, &dims); !st.ok()) {
      Problem(path, "dataset " + name + ": " + st.message());
      return;
    }
    const std::size_t width = dims.size() == 2 ? static_cast<std::size_t>(dims[1]) : 1;
    std::size_t bad = 0, first = 0;
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (!std::isfinite(values[i]) && bad++ == 0) first = i;
    }
    if (bad > 0) {
      std::string at = "row " + std::to_string(first / width);
      if (dims.size() == 2) {
        const int column = static_cast<int>(first % width);
        at += ", column " + std::to_string(column);
        if (blocks != nullptr) at += " (block " + BlockOf(*blocks, column) + ")";
      }
      Problem(path, name + " has " + std::to_string(bad) + " NaN or Inf value" + (bad == 1 ? "" : "s") +
                        ", first at " + at);
    }
  }

  // The per-row columns /clip, /frame and /mirrored against the clips table.
  void CheckRowColumns(const std::string& path, const pipeline::ShardInfo& entry, const formats::H5Reader& r,
                       const std::vector<ClipInfo>& clips, std::map<std::string, bool>& per_row_ok) {
    std::vector<std::uint64_t> dims;
    std::vector<std::uint32_t> clip, frame;
    std::vector<std::uint8_t> mirrored;
    if (per_row_ok["/clip"] && r.ReadUInt32("/clip", &clip, &dims).ok()) {
      if (per_row_ok["/frame"] && !r.ReadUInt32("/frame", &frame, &dims).ok()) frame.clear();
      if (per_row_ok["/mirrored"] && !r.ReadUInt8("/mirrored", &mirrored, &dims).ok()) mirrored.clear();
      std::size_t out_of_range = 0, wrong_split = 0, wrong_mirror = 0, bad_frame = 0;
      std::size_t first_range = 0, first_split = 0, first_mirror = 0, first_frame = 0;
      for (std::size_t i = 0; i < clip.size(); ++i) {
        if (clip[i] >= clips.size()) {
          if (out_of_range++ == 0) first_range = i;
          continue;
        }
        const ClipInfo& c = clips[clip[i]];
        used_clips_[clip[i]].insert(entry.split);
        if (!c.split.empty() && c.split != entry.split && wrong_split++ == 0) first_split = i;
        if (i < mirrored.size() && c.has_mirrored && (mirrored[i] != 0) != c.mirrored && wrong_mirror++ == 0) first_mirror = i;
        if (i < frame.size() && static_cast<std::int64_t>(frame[i]) >= c.frames && bad_frame++ == 0) first_frame = i;
      }
      if (out_of_range > 0) {
        Problem(path, "/clip: " + std::to_string(out_of_range) + " rows name a clip outside the clips table (" +
                          std::to_string(clips.size()) + " entries), first at row " + std::to_string(first_range) +
                          " (value " + std::to_string(clip[first_range]) + ")");
      }
      if (wrong_split > 0) {
        Problem(path, "/clip: " + std::to_string(wrong_split) + " rows come from a clip of the other split, first at row " +
                          std::to_string(first_split) + " (clip " + std::to_string(clip[first_split]) + ", " +
                          clips[clip[first_split]].split + ")");
      }
      if (wrong_mirror > 0) {
        Problem(path, "/mirrored: " + std::to_string(wrong_mirror) + " rows disagree with their clip's mirrored flag, "
                          "first at row " + std::to_string(first_mirror));
      }
      if (bad_frame > 0) {
        Problem(path, "/frame: " + std::to_string(bad_frame) + " rows name a frame beyond their clip's frames, first at row " +
                          std::to_string(first_frame) + " (frame " + std::to_string(frame[first_frame]) + " of " +
                          std::to_string(clips[clip[first_frame]].frames) + ")");
      }
    }
  }

  // /gait holds gait classes.
  void CheckGait(const std::string& path, const formats::H5Reader& r, std::map<std::string, bool>& per_row_ok) {
    std::vector<std::uint64_t> dims;
    std::vector<std::uint8_t> gait;
    if (per_row_ok["/gait"] && r.ReadUInt8("/gait", &gait, &dims).ok()) {
      for (std::size_t i = 0; i < gait.size(); ++i) {
        if (gait[i] >= features::kGaitClasses) {
          Problem(path, "/gait: row " + std::to_string(i) + " has class " + std::to_string(gait[i]) + ", expected 0.." +
                            std::to_string(features::kGaitClasses - 1));
          break;
        }
      }
    }
  }

  void CheckShard(const pipeline::ShardInfo& entry) {
    const std::string path = PathOf(entry.name);
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return;  // reported by CheckFiles
    std::unique_ptr<formats::H5Reader> r;
    if (Status st = formats::H5Reader::Open(path, &r); !st.ok()) {
      Problem(path, "cannot be opened as HDF5: " + st.message());
      return;
    }
    CheckRootAttributes(path, *r);
    LayoutInfo layout;
    const bool layout_ok = CheckLayoutAttribute(path, entry, *r, &layout);
    std::vector<ClipInfo> clips;
    const bool clips_ok = CheckClipsAttribute(path, entry, *r, &clips);
    ShardShapes shapes = CheckShapes(path, entry, *r, layout_ok ? &layout : nullptr);
    CheckNorm(path, *r, shapes.x_dim, shapes.y_dim);
    if (shapes.x_ok) CheckFinite(path, *r, "/X", layout_ok ? &layout.x : nullptr);
    if (shapes.y_ok) CheckFinite(path, *r, "/Y", layout_ok ? &layout.y : nullptr);
    if (shapes.p_ok) CheckFinite(path, *r, "/P", nullptr);
    if (!clips_ok) return;
    CheckRowColumns(path, entry, *r, clips, shapes.per_row_ok);
    CheckGait(path, *r, shapes.per_row_ok);
  }

  // Train and validation are split by clip: a clip's rows are in one split, and a mirror is in
  // its original's split.
  void CheckSplitRule() {
    const std::string path = shards_.empty() ? dir_ : PathOf(shards_.front().name);
    for (const auto& [id, splits] : used_clips_) {
      if (splits.size() > 1) {
        const std::string name = id < clips_.size() ? " (" + clips_[id].name + ")" : "";
        Problem(dir_, "clip " + std::to_string(id) + name + " has rows in both train and val shards");
      }
    }
    std::map<std::string, std::string> split_of_original;
    for (const ClipInfo& c : clips_) {
      if (c.name.empty() || c.split.empty()) continue;
      const std::string original = pipeline::OriginalId(c.name);
      auto [it, inserted] = split_of_original.emplace(original, c.split);
      if (!inserted && it->second != c.split) {
        Problem(path, "clips table: " + c.name + " is in " + c.split + " but its original " + original + " is in " + it->second +
                          " (a mirror goes with its original)");
      }
    }
  }

  std::string dir_;
  VerifyResult result_;
  std::vector<pipeline::ShardInfo> shards_;
  std::int64_t manifest_x_dim_ = -1, manifest_y_dim_ = -1;
  std::string manifest_layout_name_;
  std::string stats_name_, stats_sha_, stats_path_;
  pipeline::StatsFile stats_;
  bool have_stats_ = false;
  std::string first_layout_, first_layout_shard_, first_clips_, first_clips_shard_;
  std::vector<ClipInfo> clips_;                       // of the first shard that has a valid table
  std::map<std::uint32_t, std::set<std::string>> used_clips_;  // clip id -> splits of its rows
};

}  // namespace

VerifyResult VerifyDataset(const std::string& dir) { return Verifier(dir).Run(); }

std::string FormatProblem(const VerifyProblem& problem) { return problem.file + ": " + problem.what; }

}  // namespace mocapforge::inspect
