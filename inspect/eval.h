// `mocapforge eval` (docs/eval.md): BVH files measured as the MCS-T paper does, beside a config's
// or dataset's reference captures, each through the pipeline's own ingest (in a scratch directory,
// removed after) and automatic labels. Canonical space; deg/s, m, m/s. One run at a time.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/status.h"
#include "inspect/eval_measures.h"

namespace mocapforge::inspect {

struct EvalOptions {
  std::vector<std::string> motion;  // BVH files, one column each (duplicates dropped)
  // "" = none; a config TOML file (its inputs are the reference captures) or a dataset
  // directory (its manifest's shards name the clips and the config that built them).
  std::string reference;
  // "" = each clip's flat floor estimate; else a heightmap (.txt, .pgm, .f32, .raw) or mesh
  // (.obj) in canonical space (metres, Y up) under the motion files.
  std::string terrain;
  // Heightmap cell size and height scale (none of the formats stores them); unset = the
  // reference config's terrain.cell_m / height_scale, else that key's default.
  std::optional<double> terrain_cell_m;
  std::optional<double> terrain_height_scale;
  int threads = 0;  // ingest threads, 0 = OpenMP's default

  // Every problem at once (kConfig): no motion file, a bad cell size or scale, a terrain file
  // of unknown type.
  Status Check() const;
};

// One column of the table.
struct EvalColumn {
  std::string name;    // the motion file's name, or "reference"
  std::string path;    // the motion file, or the config / dataset directory
  std::string ground;  // what penetration is measured against
  int rotation_joints = 0;  // joints with rotation channels (the joint angle update's joints)
  EvalFigures figures;
};

struct EvalReport {
  double fps = 0.0;                 // canonical rate every figure is measured at
  std::string reference_kind = "none";  // "none", "config" or "dataset"
  std::vector<EvalColumn> motion;   // in the order given
  std::optional<EvalColumn> reference;  // the reference captures pooled
  std::vector<std::string> warnings;
};

// Runs the evaluation. Errors: a config that does not load (kConfig, exit 2); a motion file that
// cannot be read, parsed ("file:line:col: ...") or canonicalised, a motion skeleton that differs
// from the reference's (naming the joints), a dataset or terrain that cannot be read, or no
// usable reference clip (kBadInput, exit 3).
Status RunEval(const EvalOptions& options, EvalReport* report);

// The figures as a text table: one row per figure, one column per motion file and one for the
// reference.
std::string EvalTable(const EvalReport& report);

// The figures as JSON (fields in docs/eval.md); undefined figures (no contact, no frame pair)
// are null.
nlohmann::json EvalJson(const EvalReport& report);

// "" when the skeletons have the same joints with the same parents in the same order; else what
// differs, naming the joints ("missing joints: a, b; ...").
struct SkeletonShape {
  std::vector<std::string> names;
  std::vector<int> parents;
};
std::string SkeletonDifference(const SkeletonShape& motion, const SkeletonShape& reference);

}  // namespace mocapforge::inspect
