// The train/validation split of a dataset (DESIGN.md section 7, docs/format.md, the split rule):
// by clip, never by row; a mirror goes with its original (one group per original); groups are
// ordered by a seeded sha256 key and the first ValidationGroupCount of them are validation.
// Pure functions on ids: thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mocapforge::pipeline {

// Validation groups among `groups` groups: round(val_fraction * groups), at least one when
// val_fraction > 0 and there are two groups or more, never all of them. Non-decreasing in groups.
std::size_t ValidationGroupCount(std::size_t groups, double val_fraction);

// The key that orders groups for the split: sha256 hex of "<seed>:<original id>".
std::string SplitKey(const std::string& original_id, std::uint64_t seed);

// The distinct originals of `ids`, ordered by SplitKey.
std::vector<std::string> GroupsByKey(const std::vector<std::string>& ids, std::uint64_t seed);

// The split of each clip: true for validation. Clips are grouped by original (a mirror with its
// original); groups are ordered by SplitKey and the first ValidationGroupCount go to validation.
// The shard stage passes the clips that have rows (docs/format.md, the split rule), so a clip
// skipped by an earlier stage takes no validation slot.
std::vector<bool> SplitClips(const std::vector<std::string>& ids, double val_fraction, std::uint64_t seed);

// The original's id of a clip id (strips the mirror suffix).
std::string OriginalId(const std::string& id);

}  // namespace mocapforge::pipeline
