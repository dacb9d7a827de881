#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "formats/sha256.h"
#include "pipeline/dataset_files.h"
#include "pipeline/dataset_split.h"
#include "pipeline/shard_stage.h"

namespace mocapforge::pipeline {
namespace fs = std::filesystem;

Status MergeStats(const std::string& out_dir, const std::vector<std::string>& part_dirs, MergeResult* result) {
  *result = MergeResult{};
  std::vector<std::string> dirs = part_dirs;
  std::sort(dirs.begin(), dirs.end());  // a fixed order, whatever order the shell gives
  dirs.erase(std::unique(dirs.begin(), dirs.end()), dirs.end());
  if (dirs.empty()) return Status::Error(ErrorKind::kConfig, "merge-stats: no partition directories given");

  // Pass 1: the partitions, their groups, and the split over all of them.
  StatsFile first;
  std::string first_path;
  int count = 0;
  std::map<int, std::string> path_of_index;
  std::vector<std::string> all_groups, shas;
  std::map<std::string, std::string> part_of_group;
  for (const std::string& d : dirs) {
    StatsFile part;
    const std::string path = d + "/stats.h5";
    if (Status s = ReadStatsFile(path, &part); !s.ok()) return s;
    if (part.kind != "partial") {
      return Status::Error(ErrorKind::kBadInput, path + ": expected partial statistics of a --partition build, found '" +
                                                     part.kind + "'");
    }
    if (part.partition.size() != 2 || part.partition[1] < 2 || part.partition[0] < 0 ||
        part.partition[0] >= part.partition[1]) {
      return Status::Error(ErrorKind::kBadInput, path + ": has no valid partition attribute (I, N)");
    }
    if (count == 0) count = part.partition[1];
    if (part.partition[1] != count) {
      return Status::Error(ErrorKind::kBadInput, path + ": partition " + std::to_string(part.partition[0]) + "/" +
                                                     std::to_string(part.partition[1]) + " of another partitioning than " +
                                                     path_of_index.begin()->second + " (of " + std::to_string(count) + ")");
    }
    if (!path_of_index.emplace(part.partition[0], path).second) {
      return Status::Error(ErrorKind::kBadInput, path + ": partition " + std::to_string(part.partition[0]) + "/" +
                                                     std::to_string(count) + " is also " + path_of_index[part.partition[0]]);
    }
    if (!part.layout_json.empty()) {  // empty partitions have no layout
      if (first_path.empty()) {
        first = part;
        first_path = path;
      } else if (part.layout_json != first.layout_json || part.config_toml != first.config_toml) {
        return Status::Error(ErrorKind::kBadInput, path + ": its layout or config differs from " + first_path + "'s");
      }
    }
    for (const std::string& g : part.groups) {
      if (!part_of_group.emplace(g, path).second) {
        return Status::Error(ErrorKind::kBadInput, path + ": group " + g + " is also in " + part_of_group[g]);
      }
      all_groups.push_back(g);
    }
    std::string sha;
    if (Status s = formats::Sha256File(path, &sha); !s.ok()) return s;
    shas.push_back(sha);
  }
  for (int i = 0; i < count; ++i) {
    if (!path_of_index.count(i)) {
      return Status::Error(ErrorKind::kBadInput, "merge-stats: partition " + std::to_string(i) + "/" +
                                                     std::to_string(count) + " is missing (give every part-I-of-" +
                                                     std::to_string(count) + " directory)");
    }
  }
  if (first_path.empty()) return Status::Error(ErrorKind::kBadInput, "merge-stats: no partition has rows");
  formats::Config config;
  if (Status s = formats::LoadConfig(first.config_toml, first_path + " (config attribute)", &config); !s.ok()) {
    return s;
  }
  const std::vector<std::string> groups = GroupsByKey(all_groups, config.output.seed);
  const std::size_t n_val = ValidationGroupCount(groups.size(), config.output.val_fraction);
  const std::set<std::string> val(groups.begin(), groups.begin() + static_cast<std::ptrdiff_t>(n_val));

  // Pass 2: every partition's training statistics and its candidates that are training, in the
  // sorted order of the directories, each partition's candidates in key order.
  StatsFile merged;
  merged.kind = "merged";
  merged.layout_json = first.layout_json;
  merged.config_toml = first.config_toml;
  merged.x = features::ColumnStats(first.x.dims());
  merged.y = features::ColumnStats(first.y.dims());
  merged.parts = shas;
  std::size_t val_found = 0;
  for (const std::string& d : dirs) {
    StatsFile part;
    const std::string path = d + "/stats.h5";
    if (Status s = ReadStatsFile(path, &part); !s.ok()) return s;
    if (part.layout_json.empty()) continue;
    merged.x.Merge(part.x);
    merged.y.Merge(part.y);
    for (std::size_t k = 0; k < part.candidates.size(); ++k) {
      if (val.count(part.candidates[k])) {
        ++val_found;
        continue;
      }
      merged.x.Merge(part.candidate_x[k]);
      merged.y.Merge(part.candidate_y[k]);
    }
  }
  if (val_found != val.size()) {
    return Status::Error(ErrorKind::kInternal, "merge-stats: " + std::to_string(val.size() - val_found) +
                                                   " validation groups are not among the partitions' candidates");
  }
  if (merged.x.count == 0) return Status::Error(ErrorKind::kBadInput, "merge-stats: the training split has no rows");
  const nlohmann::json lj = nlohmann::json::parse(merged.layout_json, nullptr, false);
  merged.norm_x = features::MakeNormalisation(merged.x, LayoutBlocks(lj, "x"), config.stats);
  merged.norm_y = features::MakeNormalisation(merged.y, LayoutBlocks(lj, "y"), config.stats);
  merged.val_groups.assign(groups.begin(), groups.begin() + static_cast<std::ptrdiff_t>(n_val));
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  RemoveTemporaryFiles(out_dir, [](const std::string& base) { return base == "stats.h5"; });
  if (Status s = WriteStatsFile(out_dir + "/stats.h5", merged); !s.ok()) return s;
  result->parts = static_cast<int>(dirs.size());
  result->groups = static_cast<int>(groups.size());
  result->val_groups = static_cast<int>(n_val);
  result->train_rows = static_cast<std::int64_t>(merged.x.count);
  return Status::Ok();
}

}  // namespace mocapforge::pipeline
