// The per-clip files of the work directory (DESIGN.md section 8, docs/workdir.md): their paths,
// and reading and writing WORK/clips/<id>.h5 (canonical clip), <id>.labels.h5, <id>.terrain.h5
// and <id>.features.h5, each with the hash of what produced it (ReadStageHash). Metres, Y up,
// the canonical frame rate. Writes are atomic. HDF5 is not thread-safe: callers serialise.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "features/kinematics.h"
#include "features/profile.h"
#include "features/skeleton.h"
#include "formats/status.h"

namespace mocapforge::pipeline {

inline constexpr int kClipFormatVersion = 1;    // WORK/clips/<id>.h5
inline constexpr int kStageFileFormatVersion = 1;  // <id>.labels.h5, .terrain.h5, .features.h5

// ---- paths and stage hashes -------------------------------------------------------------------

std::string ClipPath(const std::string& work_dir, const std::string& id);      // <id>.h5
std::string LabelsPath(const std::string& work_dir, const std::string& id);    // <id>.labels.h5
std::string TerrainPath(const std::string& work_dir, const std::string& id);   // <id>.terrain.h5
std::string FeaturesPath(const std::string& work_dir, const std::string& id);  // <id>.features.h5

enum class ClipFile : std::uint8_t { kClip, kLabels, kTerrain, kFeatures };

// The hash stored in a per-clip file (the clip: its ingest settings_hash; the others: the
// labels_hash, terrain_hash or features_hash that decides whether they are up to date). Empty
// when the file is missing, unreadable, or not of this kind and format version.
std::string ReadStageHash(const std::string& path, ClipFile kind);

// ---- canonical clips: WORK/clips/<id>.h5 ------------------------------------------------------

struct CanonicalClip {
  std::string id;
  std::string source;            // input BVH path
  std::string source_sha256;     // of the input file's bytes
  std::string settings_hash;     // of the ingest settings that produced it
  bool mirrored = false;
  double fps = 0.0;              // canonical rate
  double source_fps = 0.0;       // after snapping the rounded frame time
  int source_frames = 0;
  double metres_per_unit = 1.0;
  std::string unit;              // "cmu", "centimetres", ..., or "explicit"
  bool scale_guessed = false;
  char source_up = 'y';
  double standing_height_m = 0.0;
  features::Skeleton skeleton;   // offsets in metres, canonical space; no channels
  features::Profile profile;
  features::LocalMotion local;   // parent_from_joint per frame, metres
  features::GlobalMotion global; // world_from_joint per frame, metres

  int frames() const { return local.frames; }
};

// Writes the clip atomically (temporary name, then rename).
Status WriteClip(const CanonicalClip& clip, const std::string& path);
// Reads the attributes and the frame count only (no skeleton, motion or profile).
Status ReadClipHeader(const std::string& path, CanonicalClip* clip);
// Reads a whole clip back.
Status ReadClip(const std::string& path, CanonicalClip* clip);
// Reads only the attributes that decide freshness (cheap). False when the file is missing,
// unreadable or of another format version.
bool ReadClipHashes(const std::string& path, std::string* source_sha256,
                    std::string* settings_hash);

// ---- labels: WORK/clips/<id>.labels.h5 --------------------------------------------------------

// Labels of one clip as stored (for the feature stage, render and tests).
struct ClipLabels {
  int frames = 0;
  std::vector<float> contacts;  // [frames * 4]
  std::vector<float> gait;      // [frames * 5]
  std::vector<double> phase;    // [frames], cycles [0, 1)
  std::vector<double> dphase;   // [frames], cycles per frame
};

// The label stage's figures stored beside the labels (the report of an up-to-date clip).
struct LabelsSummary {
  int frames = 0;
  std::array<double, 4> duty_factor{};        // left heel, left toe, right heel, right toe
  std::array<double, 4> planted_clearance_m{};
  std::array<int, 4> slow_but_lifted_frames{};
  std::array<double, 5> gait_share{};         // share of frames per dominant class
  std::string gait_source;
  std::string phase_source;
};

Status WriteLabels(const std::string& path, const std::string& labels_hash, const ClipLabels& labels,
                   const LabelsSummary& summary);
Status ReadLabels(const std::string& path, ClipLabels* labels);
// The summary of a labels file whose labels_hash is `labels_hash`; false when it is missing,
// unreadable or stale.
bool ReadLabelsSummary(const std::string& path, const std::string& labels_hash, LabelsSummary* summary);

// ---- terrain: WORK/clips/<id>.terrain.h5 ------------------------------------------------------

// As read back. Heights are world y in metres (canonical space). Side samples are
// kSideOffsetM (pipeline/terrain_stage.h) to the root's +x (the character's left) and -x,
// facing from features/root_frame.h (the feature stage's root frames).
struct ClipTerrain {
  std::string mode;  // "flat" or "fit"
  int frames = 0;
  int variants = 0;  // the most any segment has (V)
  struct Segment {
    int row_begin = 0, row_end = 0;        // frames whose rows use this segment's terrain
    int window_begin = 0, window_end = 0;  // frames whose heights are stored (and fitted)
    int variants = 1;
    bool flat = false;
  };
  std::vector<Segment> segments;  // row ranges in order, disjoint
  // Per segment s, variant v < segments[s].variants, window frame f: centre, left, right
  // under the root, [variants][window frames][3], in segment order.
  std::vector<std::vector<double>> window_heights;
  // Per-frame views for render and report: variant v of the segment whose rows hold frame f
  // (its last variant when it has fewer than v + 1; frames outside every row range take the
  // nearest segment). root [V][frames][3] (centre, left, right), feet [V][frames][4] (left
  // heel, left toe, right heel, right toe: terrain under the joint's xz).
  std::vector<double> root_heights;
  std::vector<double> feet_heights;
  // Top-down height map per variant for render: [V][map_depth][map_width], float, cell (ix,
  // iz) at (map_origin_x + ix * map_cell_m, map_origin_z + iz * map_cell_m); each cell from
  // the segment whose row frames' root path passes nearest to it.
  int map_width = 0, map_depth = 0;
  double map_origin_x = 0.0, map_origin_z = 0.0, map_cell_m = 0.1;
  std::vector<float> map_heights;
  // Per segment, variant: the placement (source index, x, z, yaw; source -1 for a plane),
  // its score, max contact error after the correction, deepest penetration.
  struct VariantInfo {
    int source = -1;
    double x = 0.0, z = 0.0, yaw = 0.0, offset_y = 0.0, score = 0.0;
    double contact_error_m = 0.0, penetration_m = 0.0;
  };
  std::vector<std::vector<VariantInfo>> variant_info;
  std::vector<std::string> source_names;

  const double* WindowHeight(int segment, int variant, int frame) const {
    const Segment& s = segments[static_cast<std::size_t>(segment)];
    const std::size_t n = static_cast<std::size_t>(s.window_end - s.window_begin);
    return window_heights[static_cast<std::size_t>(segment)].data() +
           (static_cast<std::size_t>(variant) * n + static_cast<std::size_t>(frame - s.window_begin)) * 3;
  }
};

// The terrain stage's figures stored beside the terrain.
struct TerrainSummary {
  int variants = 0;   // the most any segment has
  int segments = 0;
  int flat_segments = 0;
  double contact_residual_before_max_m = 0.0;  // after the mean-height offset, before the RBF
  double contact_residual_max_m = 0.0;         // after the correction
  double penetration_max_m = 0.0;              // deepest free foot below the terrain
  long long ray_retries = 0;
  long long rays = 0;
};

Status WriteClipTerrain(const std::string& path, const std::string& terrain_hash, const ClipTerrain& terrain,
                        const TerrainSummary& summary);
Status ReadClipTerrain(const std::string& path, ClipTerrain* terrain);
// The summary of a terrain file whose terrain_hash is `terrain_hash`; false when it is
// missing, unreadable or stale.
bool ReadTerrainSummary(const std::string& path, const std::string& terrain_hash, TerrainSummary* summary);

// ---- feature rows: WORK/clips/<id>.features.h5 ------------------------------------------------

// The rows of one clip as stored: X, Y, P, and per row frame, terrain variant and gait.
struct ClipRows {
  int count = 0;
  int x_dim = 0;
  int y_dim = 0;
  std::vector<float> x, y, p;
  std::vector<std::uint32_t> frame;
  std::vector<std::uint16_t> terrain;
  std::vector<std::uint8_t> gait;
  std::string layout_json;
  // No rows; the columns keep their memory for the next clip.
  void Clear() {
    count = 0;
    for (auto* v : {&x, &y, &p}) v->clear();
    frame.clear();
    terrain.clear();
    gait.clear();
  }
};

// What a features file holds, without its rows.
struct RowsSummary {
  int rows = 0;  // over all variants
  int variants = 0;
  int x_dim = 0;
  int y_dim = 0;
  std::string layout_json;
};

Status WriteClipRows(const std::string& path, const std::string& features_hash, const ClipRows& rows, int variants);
Status ReadClipRows(const std::string& path, ClipRows* rows);
// The summary of a features file whose features_hash is `features_hash`; false when it is
// missing, unreadable or stale.
bool ReadRowsSummary(const std::string& path, const std::string& features_hash, RowsSummary* summary);

}  // namespace mocapforge::pipeline
