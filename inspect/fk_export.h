// `mocapforge fk`: global positions and rotations of a BVH file written to HDF5
// (/positions float32 [F,J,3], /rotations float32 [F,J,4] as w,x,y,z; file units, the file's
// frame rate; attributes joints, parents, fps). Thread-safe except for HDF5 itself.
#pragma once

#include <string>

#include "formats/status.h"
#include "pipeline/raw_clip.h"

namespace mocapforge::inspect {

Status WriteForwardKinematics(const pipeline::RawClip& clip, const std::string& out_path);

}  // namespace mocapforge::inspect
