// Rows for the mcst layout (MCS-T, Wang et al. 2023, eq. 3) and the pfnn layout (Holden et al.
// 2017, as PFNN's generate_database.py builds its database).
#include "features/rows.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "features/gait.h"

namespace mocapforge::features {
namespace {

int Step(double fps) { return std::max(1, static_cast<int>(std::lround(fps / 6.0))); }

// Writes values into a row at a cursor.
struct Cursor {
  float* p;
  void Put(double v) { *p++ = static_cast<float>(v); }
};

}  // namespace

void EncodeRotation(const Eigen::Quaterniond& q_in, formats::RotationEncoding encoding, float* out) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  switch (encoding) {
    case formats::RotationEncoding::kLog: {
      const Eigen::Vector3d v = q.vec();
      const double len = v.norm();
      const double scale = len > 1e-12 ? std::atan2(len, q.w()) / len : 1.0;
      for (int a = 0; a < 3; ++a) out[a] = static_cast<float>(v[a] * scale);
      return;
    }
    case formats::RotationEncoding::kQuat:
      out[0] = static_cast<float>(q.w());
      out[1] = static_cast<float>(q.x());
      out[2] = static_cast<float>(q.y());
      out[3] = static_cast<float>(q.z());
      return;
    case formats::RotationEncoding::k6d: {
      const Eigen::Matrix3d m = q.toRotationMatrix();
      for (int c = 0; c < 2; ++c) {
        for (int r = 0; r < 3; ++r) out[3 * c + r] = static_cast<float>(m(r, c));
      }
      return;
    }
  }
}

void RowRange(int frames, double fps, const RowOptions& options, int* first, int* last) {
  if (options.layout == formats::Layout::kPfnn) {
    *first = 60;
    *last = frames - 62;
    return;
  }
  const int step = Step(fps);
  // The largest offset, whatever the order (the config checks ascending order; callers of
  // the kernel need not).
  const int kmax = options.past_frames.empty()
                       ? 0
                       : *std::max_element(options.past_frames.begin(), options.past_frames.end());
  *first = std::max({6 * step, kmax + 1, 1});
  *last = frames - 2 - 5 * step;
}

std::vector<int> FeatureJoints(const Skeleton& skeleton, const Profile& profile) {
  const int hips = profile.hips.index;
  std::vector<int> joints;
  for (int j = 0; j < skeleton.joint_count(); ++j) {
    int a = j;
    while (a >= 0 && a != hips) a = skeleton.parents[static_cast<std::size_t>(a)];
    if (a == hips) joints.push_back(j);
  }
  return joints;
}

Layout MakeLayout(const Profile& profile, int joints, const RowOptions& options) {
  if (options.layout == formats::Layout::kPfnn) return PfnnLayout(joints);
  return McstLayout(joints, static_cast<int>(profile.groups.size()),
                    static_cast<int>(options.past_frames.size()), options.rotation);
}

void ComputeRootFramesFor(const GlobalMotion& g, const Profile& profile, double fps, double sigma_s,
                          RootFrames* out) {
  const int frames = g.frames;
  std::vector<Eigen::Vector3d> hips(static_cast<std::size_t>(frames)), ls(hips.size()), rs(hips.size()),
      lh(hips.size()), rh(hips.size());
  for (int f = 0; f < frames; ++f) {
    const std::size_t u = static_cast<std::size_t>(f);
    hips[u] = g.position[g.index(f, profile.hips.index)];
    ls[u] = g.position[g.index(f, profile.left_shoulder.index)];
    rs[u] = g.position[g.index(f, profile.right_shoulder.index)];
    lh[u] = g.position[g.index(f, profile.left_hip.index)];
    rh[u] = g.position[g.index(f, profile.right_hip.index)];
  }
  ComputeRootFrames(hips, ls, rs, lh, rh, fps, sigma_s, out);
}

double FlatFloorHeight(const GlobalMotion& g, const Skeleton& skeleton, const Profile& profile) {
  std::vector<double> lowest(static_cast<std::size_t>(g.frames));
  for (int f = 0; f < g.frames; ++f) {
    double low = INFINITY;
    for (int j : profile.contact_joints()) {
      const std::size_t i = g.index(f, j);
      low = std::min(low, g.position[i].y());
      if (skeleton.has_end_site[static_cast<std::size_t>(j)]) {
        low = std::min(low, (g.position[i] + g.rotation[i] * skeleton.end_sites[static_cast<std::size_t>(j)]).y());
      }
    }
    lowest[static_cast<std::size_t>(f)] = low;
  }
  if (lowest.empty()) return 0.0;
  const std::size_t k = static_cast<std::size_t>(0.05 * static_cast<double>(lowest.size() - 1));
  std::nth_element(lowest.begin(), lowest.begin() + static_cast<std::ptrdiff_t>(k), lowest.end());
  return lowest[k];
}

namespace {

// Shared per-clip state of the row loop.
struct Context {
  const ClipSignals& clip;
  const RowOptions& options;
  const RootFrames& root;
  int step = 10;
  std::span<const int> joints;  // feature joints, in order
  // Per-row working memory, allocated once per ExtractRows call (not once per row).
  struct Scratch {
    std::vector<Eigen::Vector3d> pos, vel;  // indexed by joint id
    // Coarse means, [past frame][group]: position, velocity.
    std::vector<std::array<Eigen::Vector3d, 2>> coarse;
  };
  Scratch* scratch = nullptr;

  const Eigen::Vector3d& P(int f, int j) const { return clip.global->position[clip.global->index(f, j)]; }
  const Eigen::Quaterniond& Q(int f, int j) const { return clip.global->rotation[clip.global->index(f, j)]; }
  double Height(int f, int which) const { return clip.heights[static_cast<std::size_t>(f) * 3 + static_cast<std::size_t>(which)]; }
  // Mean centre height of the trajectory window of frame i.
  double WindowMean(int i) const {
    double sum = 0.0;
    for (int s = 0; s < kTrajectorySamples; ++s) sum += Height(i + (s - 6) * step, 0);
    return sum / kTrajectorySamples;
  }
};

void McstRow(const Context& c, int i, float* x, float* y) {
  const ClipSignals& clip = c.clip;
  const RootFrames& R = c.root;
  const double fps = clip.fps;
  const double hm = c.WindowMean(i);
  const Profile& profile = *clip.profile;
  Cursor cx{x};
  // Fine past, then coarse past: per k, per joint (group), position then velocity.
  // Indexed by joint id; only the feature joints are filled (coarse groups hold only those).
  std::vector<Eigen::Vector3d>& pos = c.scratch->pos;
  std::vector<Eigen::Vector3d>& vel = c.scratch->vel;
  pos.resize(static_cast<std::size_t>(clip.global->joints));
  vel.resize(pos.size());
  auto local_pose = [&](int j_frame, int root_frame) {
    const Eigen::Quaterniond rw = R.RootFromWorld(root_frame);
    for (int j : c.joints) {
      Eigen::Vector3d p = R.PointInRoot(root_frame, c.P(j_frame, j));
      p.y() -= hm;
      pos[static_cast<std::size_t>(j)] = p;
      vel[static_cast<std::size_t>(j)] = rw * ((c.P(j_frame, j) - c.P(j_frame - 1, j)) * fps);
    }
  };
  std::vector<std::array<Eigen::Vector3d, 2>>& coarse = c.scratch->coarse;
  coarse.clear();
  for (int k : c.options.past_frames) {
    const int jf = i - k;
    local_pose(jf, c.options.past_relative_to == formats::PastFrame::kOwn ? jf : i);
    for (int j : c.joints) {
      for (int a = 0; a < 3; ++a) cx.Put(pos[static_cast<std::size_t>(j)][a]);
      for (int a = 0; a < 3; ++a) cx.Put(vel[static_cast<std::size_t>(j)][a]);
    }
    for (const CoarseGroup& g : profile.groups) {
      Eigen::Vector3d mp = Eigen::Vector3d::Zero(), mv = Eigen::Vector3d::Zero();
      for (int j : g.joints) {
        mp += pos[static_cast<std::size_t>(j)];
        mv += vel[static_cast<std::size_t>(j)];
      }
      const double n = static_cast<double>(g.joints.size());
      coarse.push_back({mp / n, mv / n});
    }
  }
  for (const auto& pv : coarse) {  // past frame-major, then group: as they were pushed
    for (int a = 0; a < 3; ++a) cx.Put(pv[0][a]);
    for (int a = 0; a < 3; ++a) cx.Put(pv[1][a]);
  }
  // Trajectory T_i: positions x.., z..; directions x.., z..; heights c.., l.., r..; gaits.
  Eigen::Vector3d tp[kTrajectorySamples], td[kTrajectorySamples];
  for (int s = 0; s < kTrajectorySamples; ++s) {
    const int j = i + (s - 6) * c.step;
    tp[s] = R.PointInRoot(i, R.position[static_cast<std::size_t>(j)]);
    const Eigen::Vector2d& f = R.facing[static_cast<std::size_t>(j)];
    td[s] = R.DirectionInRoot(i, Eigen::Vector3d(f.x(), 0.0, f.y()));
  }
  for (int s = 0; s < kTrajectorySamples; ++s) cx.Put(tp[s].x());
  for (int s = 0; s < kTrajectorySamples; ++s) cx.Put(tp[s].z());
  for (int s = 0; s < kTrajectorySamples; ++s) cx.Put(td[s].x());
  for (int s = 0; s < kTrajectorySamples; ++s) cx.Put(td[s].z());
  for (int which = 0; which < 3; ++which) {
    for (int s = 0; s < kTrajectorySamples; ++s) cx.Put(c.Height(i + (s - 6) * c.step, which) - hm);
  }
  for (int g = 0; g < kGaitClasses; ++g) {
    for (int s = 0; s < kTrajectorySamples; ++s) {
      cx.Put(clip.gait[static_cast<std::size_t>(i + (s - 6) * c.step) * kGaitClasses + static_cast<std::size_t>(g)]);
    }
  }

  Cursor cy{y};
  // Root velocity from i to i+1 in root frame i (m/s) and yaw rate (rad/s).
  const Eigen::Vector3d rv = R.DirectionInRoot(i, (R.position[static_cast<std::size_t>(i + 1)] - R.position[static_cast<std::size_t>(i)]) * fps);
  cy.Put(rv.x());
  cy.Put(rv.z());
  cy.Put(WrapAngle(R.yaw[static_cast<std::size_t>(i + 1)] - R.yaw[static_cast<std::size_t>(i)]) * fps);
  for (int k = 0; k < 4; ++k) cy.Put(clip.contacts[static_cast<std::size_t>(i) * 4 + static_cast<std::size_t>(k)]);
  // Future trajectory: T_{i+1} samples 6..11 in root frame i+1.
  Eigen::Vector3d fp[kFutureSamples], fd[kFutureSamples];
  for (int s = 0; s < kFutureSamples; ++s) {
    const int j = i + 1 + s * c.step;
    fp[s] = R.PointInRoot(i + 1, R.position[static_cast<std::size_t>(j)]);
    const Eigen::Vector2d& f = R.facing[static_cast<std::size_t>(j)];
    fd[s] = R.DirectionInRoot(i + 1, Eigen::Vector3d(f.x(), 0.0, f.y()));
  }
  for (int s = 0; s < kFutureSamples; ++s) cy.Put(fp[s].x());
  for (int s = 0; s < kFutureSamples; ++s) cy.Put(fp[s].z());
  for (int s = 0; s < kFutureSamples; ++s) cy.Put(fd[s].x());
  for (int s = 0; s < kFutureSamples; ++s) cy.Put(fd[s].z());
  // Pose of frame i.
  local_pose(i, i);
  const Eigen::Quaterniond rw = R.RootFromWorld(i);
  const int rwidth = RotationWidth(c.options.rotation);
  for (int j : c.joints) {
    for (int a = 0; a < 3; ++a) cy.Put(pos[static_cast<std::size_t>(j)][a]);
    for (int a = 0; a < 3; ++a) cy.Put(vel[static_cast<std::size_t>(j)][a]);
    EncodeRotation(rw * c.Q(i, j), c.options.rotation, cy.p);
    cy.p += rwidth;
  }
}

// PFNN's row, with its units (cm, per frame at 60 fps) and conventions.
void PfnnRow(const Context& c, int i, float* x, float* y) {
  const ClipSignals& clip = c.clip;
  const RootFrames& R = c.root;
  const double u = c.options.pfnn_units_per_metre;
  const int hips = clip.profile->hips.index;
  const double hm = c.WindowMean(i);
  const int w = kTrajectorySamples;
  Cursor cx{x};
  // PFNN's local positions: x, z relative to the hips, y kept, rotated into the root frame.
  auto local_position = [&](int f, int j) {
    Eigen::Vector3d d = c.P(f, j) - c.P(f, hips);
    d.y() = c.P(f, j).y();
    return R.RootFromWorld(f) * d;
  };
  auto trajectory = [&](int at, int first, int samples, Cursor* cur) {
    Eigen::Vector3d p[kTrajectorySamples], d[kTrajectorySamples];
    for (int s = 0; s < samples; ++s) {
      const int j = first + s * c.step;
      p[s] = R.RootFromWorld(at) * (c.P(j, hips) - c.P(at, hips));
      const Eigen::Vector2d& f = R.facing[static_cast<std::size_t>(j)];
      d[s] = R.RootFromWorld(at) * Eigen::Vector3d(f.x(), 0.0, f.y());
    }
    for (int s = 0; s < samples; ++s) cur->Put(p[s].x() * u);
    for (int s = 0; s < samples; ++s) cur->Put(p[s].z() * u);
    for (int s = 0; s < samples; ++s) cur->Put(d[s].x());
    for (int s = 0; s < samples; ++s) cur->Put(d[s].z());
  };
  trajectory(i, i - 6 * c.step, w, &cx);
  // Gaits as PFNN's six columns: stand, walk, jog, crouch, jump, unused.
  static constexpr int kFromOurs[kPfnnGaitColumns] = {0, 1, 2, 4, 3, -1};
  for (int g = 0; g < kPfnnGaitColumns; ++g) {
    for (int s = 0; s < w; ++s) {
      const std::size_t f = static_cast<std::size_t>(i + (s - 6) * c.step);
      cx.Put(kFromOurs[g] < 0 ? 0.0f : clip.gait[f * kGaitClasses + static_cast<std::size_t>(kFromOurs[g])]);
    }
  }
  for (int j : c.joints) {
    Eigen::Vector3d p = local_position(i - 1, j) * u;
    p.y() -= hm * u;
    for (int a = 0; a < 3; ++a) cx.Put(p[a]);
  }
  for (int j : c.joints) {
    const Eigen::Vector3d v = R.RootFromWorld(i - 1) * (c.P(i, j) - c.P(i - 1, j)) * u;
    for (int a = 0; a < 3; ++a) cx.Put(v[a]);
  }
  // Heights: PFNN's 'r' block is at +x of the root (our left), then centre, then 'l' (-x).
  for (int which : {1, 0, 2}) {
    for (int s = 0; s < w; ++s) cx.Put((c.Height(i + (s - 6) * c.step, which) - hm) * u);
  }

  Cursor cy{y};
  const Eigen::Vector3d rv = R.RootFromWorld(i) * (c.P(i + 1, hips) - c.P(i, hips)) * u;
  cy.Put(rv.x());
  cy.Put(rv.z());
  // PFNN's Pivots of root_rotation[i+1] * -root_rotation[i]: minus the yaw change.
  cy.Put(-WrapAngle(R.yaw[static_cast<std::size_t>(i + 1)] - R.yaw[static_cast<std::size_t>(i)]));
  cy.Put(clip.dphase[static_cast<std::size_t>(i)]);
  for (int k = 0; k < 4; ++k) cy.Put(clip.contacts[static_cast<std::size_t>(i) * 4 + static_cast<std::size_t>(k)]);
  trajectory(i + 1, i + 1, kFutureSamples, &cy);
  for (int j : c.joints) {
    Eigen::Vector3d p = local_position(i, j) * u;
    p.y() -= hm * u;
    for (int a = 0; a < 3; ++a) cy.Put(p[a]);
  }
  for (int j : c.joints) {
    const Eigen::Vector3d v = R.RootFromWorld(i) * (c.P(i + 1, j) - c.P(i, j)) * u;
    for (int a = 0; a < 3; ++a) cy.Put(v[a]);
  }
  for (int j : c.joints) {
    EncodeRotation(R.RootFromWorld(i) * c.Q(i, j), formats::RotationEncoding::kLog, cy.p);
    cy.p += 3;
  }
}

}  // namespace

void ExtractRows(const ClipSignals& clip, const Layout& layout, const RowOptions& options, Rows* out) {
  RootFrames own_root;
  if (clip.root == nullptr) {
    ComputeRootFramesFor(*clip.global, *clip.profile, clip.fps, options.facing_sigma_s, &own_root);
  }
  Context::Scratch scratch;
  Context c{clip, options, clip.root != nullptr ? *clip.root : own_root, Step(clip.fps), clip.joints,
            &scratch};
  int first = 0, last = -1;
  RowRange(clip.frames, clip.fps, options, &first, &last);
  first = std::max(first, clip.row_begin);
  if (clip.row_end >= 0) last = std::min(last, clip.row_end - 1);
  const int count = std::max(0, last - first + 1);
  out->count = count;
  out->x_dim = layout.x_dim();
  out->y_dim = layout.y_dim();
  out->x.assign(static_cast<std::size_t>(count) * static_cast<std::size_t>(out->x_dim), 0.0f);
  out->y.assign(static_cast<std::size_t>(count) * static_cast<std::size_t>(out->y_dim), 0.0f);
  out->p.assign(layout.has_phase ? static_cast<std::size_t>(count) : 0, 0.0f);
  out->frame.resize(static_cast<std::size_t>(count));
  out->gait.resize(static_cast<std::size_t>(count));
  for (int r = 0; r < count; ++r) {
    const int i = first + r;
    float* x = out->x.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(out->x_dim);
    float* y = out->y.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(out->y_dim);
    if (options.layout == formats::Layout::kPfnn) {
      PfnnRow(c, i, x, y);
      // A phase just below 1 rounds to 1.0f in float32; on the cycle that is 0 ([0, 1)).
      float phase = static_cast<float>(clip.phase[static_cast<std::size_t>(i)]);
      if (phase >= 1.0f) phase -= 1.0f;
      out->p[static_cast<std::size_t>(r)] = phase;
    } else {
      McstRow(c, i, x, y);
    }
    out->frame[static_cast<std::size_t>(r)] = static_cast<std::uint32_t>(i);
    out->gait[static_cast<std::size_t>(r)] = static_cast<std::uint8_t>(
        DominantGait(clip.gait.subspan(static_cast<std::size_t>(i) * kGaitClasses, kGaitClasses)));
  }
}

}  // namespace mocapforge::features
