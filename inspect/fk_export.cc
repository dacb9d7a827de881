#include "inspect/fk_export.h"

#include <vector>

#include "formats/h5_file.h"

namespace mocapforge::inspect {

Status WriteForwardKinematics(const pipeline::RawClip& clip, const std::string& out_path) {
  const features::GlobalMotion& g = clip.global;
  std::vector<float> positions(g.position.size() * 3);
  std::vector<float> rotations(g.rotation.size() * 4);
  for (std::size_t i = 0; i < g.position.size(); ++i) {
    for (int a = 0; a < 3; ++a) positions[3 * i + static_cast<std::size_t>(a)] = static_cast<float>(g.position[i][a]);
    const Eigen::Quaterniond& q = g.rotation[i];
    rotations[4 * i + 0] = static_cast<float>(q.w());
    rotations[4 * i + 1] = static_cast<float>(q.x());
    rotations[4 * i + 2] = static_cast<float>(q.y());
    rotations[4 * i + 3] = static_cast<float>(q.z());
  }
  const std::uint64_t frames = static_cast<std::uint64_t>(g.frames);
  const std::uint64_t joints = static_cast<std::uint64_t>(g.joints);
  const std::uint64_t pos_dims[] = {frames, joints, 3};
  const std::uint64_t rot_dims[] = {frames, joints, 4};
  std::vector<std::int32_t> parents(clip.skeleton.parents.begin(), clip.skeleton.parents.end());

  std::unique_ptr<formats::H5Writer> writer;
  if (Status s = formats::H5Writer::Create(out_path, &writer); !s.ok()) return s;
  for (Status s : {writer->WriteFloat32("/positions", positions, pos_dims),
                   writer->WriteFloat32("/rotations", rotations, rot_dims),
                   writer->SetAttribute("/", "joints", clip.skeleton.names),
                   writer->SetAttribute("/", "parents", std::span<const std::int32_t>(parents)),
                   writer->SetAttribute("/", "fps", clip.file.fps()),
                   writer->SetAttribute("/", "frame_time_s", clip.file.frame_time_s),
                   writer->SetAttribute("/", "source", clip.path),
                   writer->SetAttribute("/", "rotation_order", std::string("w,x,y,z")),
                   writer->SetAttribute("/", "units", std::string("file"))}) {
    if (!s.ok()) return s;
  }
  return writer->Commit();
}

}  // namespace mocapforge::inspect
