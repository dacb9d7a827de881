#include "pipeline/dataset_split.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

#include "formats/sha256.h"
#include "pipeline/inputs.h"

namespace mocapforge::pipeline {

std::string OriginalId(const std::string& id) {
  const std::string suffix = MirrorId("");
  if (id.size() > suffix.size() && id.compare(id.size() - suffix.size(), suffix.size(), suffix) == 0) {
    return id.substr(0, id.size() - suffix.size());
  }
  return id;
}

std::size_t ValidationGroupCount(std::size_t groups, double val_fraction) {
  std::size_t n_val = static_cast<std::size_t>(std::llround(val_fraction * static_cast<double>(groups)));
  if (val_fraction > 0.0 && groups >= 2) n_val = std::max<std::size_t>(n_val, 1);
  return std::min(n_val, groups > 0 ? groups - 1 : 0);  // keep a training group
}

std::string SplitKey(const std::string& original_id, std::uint64_t seed) {
  return formats::Sha256Hex(std::to_string(seed) + ":" + original_id);
}

std::vector<std::string> GroupsByKey(const std::vector<std::string>& ids, std::uint64_t seed) {
  std::set<std::string> originals;
  for (const std::string& id : ids) originals.insert(OriginalId(id));
  std::vector<std::pair<std::string, std::string>> keyed;  // (key, original)
  for (const std::string& o : originals) keyed.push_back({SplitKey(o, seed), o});
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::string> groups;
  for (auto& [key, original] : keyed) groups.push_back(std::move(original));
  return groups;
}

std::vector<bool> SplitClips(const std::vector<std::string>& ids, double val_fraction, std::uint64_t seed) {
  const std::vector<std::string> groups = GroupsByKey(ids, seed);
  const std::set<std::string> val(groups.begin(),
                                  groups.begin() + static_cast<std::ptrdiff_t>(ValidationGroupCount(groups.size(), val_fraction)));
  std::vector<bool> is_val;
  for (const std::string& id : ids) is_val.push_back(val.count(OriginalId(id)) > 0);
  return is_val;
}

}  // namespace mocapforge::pipeline
