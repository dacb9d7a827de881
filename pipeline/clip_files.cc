#include "pipeline/clip_files.h"

#include <algorithm>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "formats/h5_file.h"

namespace mocapforge::pipeline {
namespace {

std::vector<double> Flatten(const std::vector<Eigen::Vector3d>& v) {
  std::vector<double> out(v.size() * 3);
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (int a = 0; a < 3; ++a) out[3 * i + static_cast<std::size_t>(a)] = v[i][a];
  }
  return out;
}

// Quaternions as (w, x, y, z), the file convention of DESIGN.md section 1.
std::vector<double> Flatten(const std::vector<Eigen::Quaterniond>& v) {
  std::vector<double> out(v.size() * 4);
  for (std::size_t i = 0; i < v.size(); ++i) {
    out[4 * i + 0] = v[i].w();
    out[4 * i + 1] = v[i].x();
    out[4 * i + 2] = v[i].y();
    out[4 * i + 3] = v[i].z();
  }
  return out;
}

void Unflatten(const std::vector<double>& in, std::vector<Eigen::Vector3d>* out) {
  out->resize(in.size() / 3);
  for (std::size_t i = 0; i < out->size(); ++i) (*out)[i] = {in[3 * i], in[3 * i + 1], in[3 * i + 2]};
}

void Unflatten(const std::vector<double>& in, std::vector<Eigen::Quaterniond>* out) {
  out->resize(in.size() / 4);
  for (std::size_t i = 0; i < out->size(); ++i) {
    (*out)[i] = Eigen::Quaterniond(in[4 * i], in[4 * i + 1], in[4 * i + 2], in[4 * i + 3]);
  }
}

Status Malformed(const std::string& path, const std::string& what) {
  return Status::Error(ErrorKind::kBadInput, path + ": not a mocapforge clip: " + what);
}

// The attributes of a clip file; the frame count from the shape of /local/rotations.
Status ReadHeader(const formats::H5Reader& r, const std::string& path, CanonicalClip* clip,
                  std::string* profile) {
  std::string format;
  if (!r.GetAttribute("/", "format", &format).ok() || format != "mocapforge-clip") {
    return Malformed(path, "missing format attribute");
  }
  std::vector<std::int32_t> version, mirrored, source_frames, scale_guessed;
  std::vector<std::uint64_t> dims;
  std::string up, profile_text;
  for (Status s : {r.GetAttribute("/", "format_version", &version),
                   r.GetAttribute("/", "id", &clip->id),
                   r.GetAttribute("/", "source", &clip->source),
                   r.GetAttribute("/", "source_sha256", &clip->source_sha256),
                   r.GetAttribute("/", "settings_hash", &clip->settings_hash),
                   r.GetAttribute("/", "mirrored", &mirrored),
                   r.GetAttribute("/", "source_frames", &source_frames),
                   r.GetAttribute("/", "scale_guessed", &scale_guessed),
                   r.GetAttribute("/", "fps", &clip->fps),
                   r.GetAttribute("/", "source_fps", &clip->source_fps),
                   r.GetAttribute("/", "metres_per_unit", &clip->metres_per_unit),
                   r.GetAttribute("/", "unit", &clip->unit),
                   r.GetAttribute("/", "source_up", &up),
                   r.GetAttribute("/", "standing_height_m", &clip->standing_height_m),
                   r.GetAttribute("/", "joints", &clip->skeleton.names),
                   r.GetAttribute("/", "profile", &profile_text),
                   r.Shape("/local/rotations", &dims)}) {
    if (!s.ok()) return s;
  }
  if (version.size() != 1 || version[0] != kClipFormatVersion) {
    return Malformed(path, "format_version is not " + std::to_string(kClipFormatVersion));
  }
  if (dims.size() != 3) return Malformed(path, "/local/rotations has the wrong shape");
  clip->mirrored = !mirrored.empty() && mirrored[0] != 0;
  clip->source_frames = source_frames.empty() ? 0 : source_frames[0];
  clip->scale_guessed = !scale_guessed.empty() && scale_guessed[0] != 0;
  clip->source_up = up.empty() ? 'y' : up[0];
  clip->local.frames = clip->global.frames = static_cast<int>(dims[0]);
  clip->local.joints = clip->global.joints = static_cast<int>(clip->skeleton.names.size());
  clip->local.fps = clip->fps;
  if (profile) *profile = std::move(profile_text);
  return Status::Ok();
}

// The marks of a stage file: its format name, and the attribute that holds its hash.
struct FileKind {
  const char* format;
  const char* hash_attribute;
  int version;
};

FileKind KindOf(ClipFile kind) {
  switch (kind) {
    case ClipFile::kClip: return {"mocapforge-clip", "settings_hash", kClipFormatVersion};
    case ClipFile::kLabels: return {"mocapforge-labels", "labels_hash", kStageFileFormatVersion};
    case ClipFile::kTerrain: return {"mocapforge-terrain", "terrain_hash", kStageFileFormatVersion};
    case ClipFile::kFeatures: return {"mocapforge-features", "features_hash", kStageFileFormatVersion};
  }
  return {"", "", 0};
}

// Opens a per-clip file of `kind` and reads its stored hash; null when the file is missing,
// unreadable, or of another kind or format version.
std::unique_ptr<formats::H5Reader> OpenStageFile(const std::string& path, ClipFile kind, std::string* hash) {
  const FileKind k = KindOf(kind);
  std::unique_ptr<formats::H5Reader> r;
  if (!formats::H5Reader::Open(path, &r).ok()) return nullptr;
  std::string format;
  std::vector<std::int32_t> version;
  if (!r->GetAttribute("/", "format", &format).ok() || format != k.format ||
      !r->GetAttribute("/", "format_version", &version).ok() || version.size() != 1 || version[0] != k.version ||
      !r->GetAttribute("/", k.hash_attribute, hash).ok()) {
    return nullptr;
  }
  return r;
}

// Opens a stage file whose stored hash is `hash`; null when it is missing, unreadable or stale.
std::unique_ptr<formats::H5Reader> OpenFresh(const std::string& path, ClipFile kind, const std::string& hash) {
  std::string stored;
  std::unique_ptr<formats::H5Reader> r = OpenStageFile(path, kind, &stored);
  if (r == nullptr || stored != hash) return nullptr;
  return r;
}

// The format marks every stage file (not the clip) carries at its root.
Status WriteMarks(formats::H5Writer* w, ClipFile kind, const std::string& hash) {
  const FileKind k = KindOf(kind);
  const std::int32_t version[] = {k.version};
  for (Status s : {w->SetAttribute("/", "format", std::string(k.format)),
                   w->SetAttribute("/", "format_version", std::span<const std::int32_t>(version, 1)),
                   w->SetAttribute("/", k.hash_attribute, hash)}) {
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

}  // namespace

std::string ClipPath(const std::string& work_dir, const std::string& id) {
  return work_dir + "/clips/" + id + ".h5";
}

std::string LabelsPath(const std::string& work_dir, const std::string& id) {
  return work_dir + "/clips/" + id + ".labels.h5";
}

std::string TerrainPath(const std::string& work_dir, const std::string& id) {
  return work_dir + "/clips/" + id + ".terrain.h5";
}

std::string FeaturesPath(const std::string& work_dir, const std::string& id) {
  return work_dir + "/clips/" + id + ".features.h5";
}

Status WriteClip(const CanonicalClip& clip, const std::string& path) {
  std::unique_ptr<formats::H5Writer> w;
  if (Status s = formats::H5Writer::Create(path, &w); !s.ok()) return s;
  const std::uint64_t frames = static_cast<std::uint64_t>(clip.local.frames);
  const std::uint64_t joints = static_cast<std::uint64_t>(clip.local.joints);
  const std::uint64_t j3[] = {joints, 3};
  const std::uint64_t j1[] = {joints};
  const std::uint64_t fj3[] = {frames, joints, 3};
  const std::uint64_t fj4[] = {frames, joints, 4};
  std::vector<std::int32_t> parents(clip.skeleton.parents.begin(), clip.skeleton.parents.end());
  std::vector<std::uint8_t> has_end(clip.skeleton.has_end_site.begin(), clip.skeleton.has_end_site.end());
  const std::string profile = features::ProfileToToml(clip.profile, clip.skeleton);

  const auto write_all = [&]() -> Status {
    if (Status s = w->WriteInt32("/skeleton/parents", parents, j1); !s.ok()) return s;
    if (Status s = w->WriteFloat64("/skeleton/offsets", Flatten(clip.skeleton.offsets), j3); !s.ok()) return s;
    if (Status s = w->WriteFloat64("/skeleton/end_sites", Flatten(clip.skeleton.end_sites), j3); !s.ok()) return s;
    if (Status s = w->WriteUInt8("/skeleton/has_end_site", has_end, j1); !s.ok()) return s;
    if (Status s = w->WriteFloat64("/local/translations", Flatten(clip.local.translation), fj3); !s.ok()) return s;
    if (Status s = w->WriteFloat64("/local/rotations", Flatten(clip.local.rotation), fj4); !s.ok()) return s;
    if (Status s = w->WriteFloat64("/global/positions", Flatten(clip.global.position), fj3); !s.ok()) return s;
    if (Status s = w->WriteFloat64("/global/rotations", Flatten(clip.global.rotation), fj4); !s.ok()) return s;
    const std::int32_t ints[] = {kClipFormatVersion, clip.mirrored ? 1 : 0, clip.source_frames,
                                 clip.scale_guessed ? 1 : 0};
    for (Status s : {w->SetAttribute("/", "format", std::string("mocapforge-clip")),
                     w->SetAttribute("/", "format_version", std::span<const std::int32_t>(ints, 1)),
                     w->SetAttribute("/", "id", clip.id),
                     w->SetAttribute("/", "source", clip.source),
                     w->SetAttribute("/", "source_sha256", clip.source_sha256),
                     w->SetAttribute("/", "settings_hash", clip.settings_hash),
                     w->SetAttribute("/", "mirrored", std::span<const std::int32_t>(ints + 1, 1)),
                     w->SetAttribute("/", "source_frames", std::span<const std::int32_t>(ints + 2, 1)),
                     w->SetAttribute("/", "scale_guessed", std::span<const std::int32_t>(ints + 3, 1)),
                     w->SetAttribute("/", "fps", clip.fps),
                     w->SetAttribute("/", "source_fps", clip.source_fps),
                     w->SetAttribute("/", "metres_per_unit", clip.metres_per_unit),
                     w->SetAttribute("/", "unit", clip.unit),
                     w->SetAttribute("/", "source_up", std::string(1, clip.source_up)),
                     w->SetAttribute("/", "standing_height_m", clip.standing_height_m),
                     w->SetAttribute("/", "joints", clip.skeleton.names),
                     w->SetAttribute("/", "profile", profile),
                     w->SetAttribute("/", "version", std::string(MOCAPFORGE_VERSION))}) {
      if (!s.ok()) return s;
    }
    return Status::Ok();
  };
  if (Status s = write_all(); !s.ok()) return s;  // the writer's destructor removes the temporary
  return w->Commit();
}

bool ReadClipHashes(const std::string& path, std::string* source_sha256,
                    std::string* settings_hash) {
  std::unique_ptr<formats::H5Reader> r = OpenStageFile(path, ClipFile::kClip, settings_hash);
  return r != nullptr && r->GetAttribute("/", "source_sha256", source_sha256).ok();
}

std::string ReadStageHash(const std::string& path, ClipFile kind) {
  std::string hash;
  if (OpenStageFile(path, kind, &hash) == nullptr) hash.clear();
  return hash;
}

Status ReadClipHeader(const std::string& path, CanonicalClip* clip) {
  std::unique_ptr<formats::H5Reader> r;
  if (Status s = formats::H5Reader::Open(path, &r); !s.ok()) return s;
  return ReadHeader(*r, path, clip, nullptr);
}

Status ReadClip(const std::string& path, CanonicalClip* clip) {
  std::unique_ptr<formats::H5Reader> r;
  if (Status s = formats::H5Reader::Open(path, &r); !s.ok()) return s;
  std::string profile;
  if (Status s = ReadHeader(*r, path, clip, &profile); !s.ok()) return s;
  std::vector<std::int32_t> parents;
  std::vector<std::uint8_t> has_end;
  std::vector<double> data;
  std::vector<std::uint64_t> dims;
  if (Status s = r->ReadInt32("/skeleton/parents", &parents, &dims); !s.ok()) return s;
  if (Status s = r->ReadUInt8("/skeleton/has_end_site", &has_end, &dims); !s.ok()) return s;
  const std::size_t joints = clip->skeleton.names.size();
  if (parents.size() != joints || has_end.size() != joints) return Malformed(path, "skeleton sizes");
  features::Skeleton& sk = clip->skeleton;
  sk.parents.assign(parents.begin(), parents.end());
  sk.has_end_site.assign(has_end.begin(), has_end.end());
  sk.channels.assign(joints, features::JointChannels{});
  sk.channel_count = 0;
  if (Status s = r->ReadFloat64("/skeleton/offsets", &data, &dims); !s.ok()) return s;
  Unflatten(data, &sk.offsets);
  if (Status s = r->ReadFloat64("/skeleton/end_sites", &data, &dims); !s.ok()) return s;
  Unflatten(data, &sk.end_sites);
  if (sk.offsets.size() != joints || sk.end_sites.size() != joints) return Malformed(path, "skeleton sizes");

  const auto read_motion = [&](const char* name, std::size_t width, auto* out, int* frames) -> Status {
    if (Status s = r->ReadFloat64(name, &data, &dims); !s.ok()) return s;
    if (dims.size() != 3 || dims[1] != joints || dims[2] != width) {
      return Malformed(path, std::string(name) + " has the wrong shape");
    }
    *frames = static_cast<int>(dims[0]);
    Unflatten(data, out);
    return Status::Ok();
  };
  int f1 = 0, f2 = 0, f3 = 0, f4 = 0;
  if (Status s = read_motion("/local/translations", 3, &clip->local.translation, &f1); !s.ok()) return s;
  if (Status s = read_motion("/local/rotations", 4, &clip->local.rotation, &f2); !s.ok()) return s;
  if (Status s = read_motion("/global/positions", 3, &clip->global.position, &f3); !s.ok()) return s;
  if (Status s = read_motion("/global/rotations", 4, &clip->global.rotation, &f4); !s.ok()) return s;
  if (f1 != f2 || f1 != f3 || f1 != f4) return Malformed(path, "motion datasets disagree on frames");
  clip->local.frames = clip->global.frames = f1;
  clip->local.joints = clip->global.joints = static_cast<int>(joints);
  clip->local.fps = clip->fps;
  return features::LoadProfile(profile, path + " (profile attribute)", sk, &clip->profile);
}


// ---- labels ----------------------------------------------------------------------------------

Status WriteLabels(const std::string& path, const std::string& hash, const ClipLabels& L,
                   const LabelsSummary& s) {
  std::unique_ptr<formats::H5Writer> w;
  if (Status st = formats::H5Writer::Create(path, &w); !st.ok()) return st;
  const std::uint64_t frames = static_cast<std::uint64_t>(L.frames);
  const std::uint64_t d4[] = {frames, 4};
  const std::uint64_t d5[] = {frames, 5};
  const std::uint64_t d1[] = {frames};
  std::vector<double> duty(s.duty_factor.begin(), s.duty_factor.end());
  std::vector<double> planted(s.planted_clearance_m.begin(), s.planted_clearance_m.end());
  std::vector<double> share(s.gait_share.begin(), s.gait_share.end());
  std::vector<std::int32_t> lifted(s.slow_but_lifted_frames.begin(), s.slow_but_lifted_frames.end());
  const std::uint64_t n4[] = {4};
  const std::uint64_t n5[] = {5};
  for (Status st : {w->WriteFloat32("/contacts", L.contacts, d4), w->WriteFloat32("/gait", L.gait, d5),
                    w->WriteFloat64("/phase", L.phase, d1), w->WriteFloat64("/dphase", L.dphase, d1),
                    w->WriteFloat64("/diagnostics/duty_factor", duty, n4),
                    w->WriteFloat64("/diagnostics/planted_clearance_m", planted, n4),
                    w->WriteInt32("/diagnostics/slow_but_lifted_frames", lifted, n4),
                    w->WriteFloat64("/diagnostics/gait_share", share, n5),
                    w->SetAttribute("/", "gait_source", s.gait_source),
                    w->SetAttribute("/", "phase_source", s.phase_source),
                    w->SetAttribute("/", "contact_order", std::string("left_heel,left_toe,right_heel,right_toe")),
                    w->SetAttribute("/", "gait_order", std::string("stand,walk,jog,jump,crouch"))}) {
    if (!st.ok()) return st;
  }
  if (Status st = WriteMarks(w.get(), ClipFile::kLabels, hash); !st.ok()) return st;
  return w->Commit();
}

bool ReadLabelsSummary(const std::string& path, const std::string& hash, LabelsSummary* s) {
  std::unique_ptr<formats::H5Reader> r = OpenFresh(path, ClipFile::kLabels, hash);
  if (r == nullptr) return false;
  std::vector<double> duty, planted, share;
  std::vector<std::int32_t> lifted;
  std::vector<std::uint64_t> dims;
  if (!r->ReadFloat64("/diagnostics/duty_factor", &duty, &dims).ok() || duty.size() != 4 ||
      !r->ReadFloat64("/diagnostics/planted_clearance_m", &planted, &dims).ok() || planted.size() != 4 ||
      !r->ReadFloat64("/diagnostics/gait_share", &share, &dims).ok() || share.size() != 5 ||
      !r->ReadInt32("/diagnostics/slow_but_lifted_frames", &lifted, &dims).ok() || lifted.size() != 4 ||
      !r->GetAttribute("/", "gait_source", &s->gait_source).ok() ||
      !r->GetAttribute("/", "phase_source", &s->phase_source).ok() ||
      !r->Shape("/contacts", &dims).ok() || dims.size() != 2) {
    return false;
  }
  std::copy(duty.begin(), duty.end(), s->duty_factor.begin());
  std::copy(planted.begin(), planted.end(), s->planted_clearance_m.begin());
  std::copy(share.begin(), share.end(), s->gait_share.begin());
  std::copy(lifted.begin(), lifted.end(), s->slow_but_lifted_frames.begin());
  s->frames = static_cast<int>(dims[0]);
  return true;
}

Status ReadLabels(const std::string& path, ClipLabels* labels) {
  std::unique_ptr<formats::H5Reader> r;
  if (Status s = formats::H5Reader::Open(path, &r); !s.ok()) return s;
  std::vector<std::uint64_t> dims;
  if (Status s = r->ReadFloat32("/contacts", &labels->contacts, &dims); !s.ok()) return s;
  if (dims.size() != 2 || dims[1] != 4) {
    return Status::Error(ErrorKind::kBadInput, path + ": /contacts has the wrong shape");
  }
  labels->frames = static_cast<int>(dims[0]);
  for (Status s : {r->ReadFloat32("/gait", &labels->gait, &dims), r->ReadFloat64("/phase", &labels->phase, &dims),
                   r->ReadFloat64("/dphase", &labels->dphase, &dims)}) {
    if (!s.ok()) return s;
  }
  const std::size_t f = static_cast<std::size_t>(labels->frames);
  if (labels->gait.size() != f * 5 || labels->phase.size() != f || labels->dphase.size() != f) {
    return Status::Error(ErrorKind::kBadInput, path + ": label datasets disagree on frames");
  }
  return Status::Ok();
}

// ---- terrain ---------------------------------------------------------------------------------

Status WriteClipTerrain(const std::string& path, const std::string& hash, const ClipTerrain& t,
                        const TerrainSummary& s) {
  std::unique_ptr<formats::H5Writer> w;
  if (Status st = formats::H5Writer::Create(path, &w); !st.ok()) return st;
  const std::uint64_t S = t.segments.size(), V = static_cast<std::uint64_t>(t.variants),
                      F = static_cast<std::uint64_t>(t.frames);
  std::vector<std::int32_t> segs;
  std::vector<double> windows, info;
  for (std::size_t k = 0; k < t.segments.size(); ++k) {
    const ClipTerrain::Segment& g = t.segments[k];
    segs.insert(segs.end(), {g.row_begin, g.row_end, g.window_begin, g.window_end, g.variants, g.flat ? 1 : 0});
    windows.insert(windows.end(), t.window_heights[k].begin(), t.window_heights[k].end());
    for (std::uint64_t v = 0; v < V; ++v) {
      if (v < t.variant_info[k].size()) {
        const ClipTerrain::VariantInfo& i = t.variant_info[k][v];
        info.insert(info.end(), {static_cast<double>(i.source), i.x, i.z, i.yaw, i.offset_y, i.score, i.contact_error_m, i.penetration_m});
      } else {
        info.insert(info.end(), 8, std::numeric_limits<double>::quiet_NaN());
      }
    }
  }
  const std::uint64_t sd[] = {S, 6}, wd[] = {windows.size()}, id[] = {S, V, 8}, rd[] = {V, F, 3}, fd[] = {V, F, 4},
                      md[] = {V, static_cast<std::uint64_t>(t.map_depth), static_cast<std::uint64_t>(t.map_width)};
  const std::int32_t variants[] = {t.variants};
  for (Status st : {w->WriteInt32("/segments", segs, sd), w->WriteFloat64("/window_heights", windows, wd),
                    w->WriteFloat64("/variants", info, id), w->WriteFloat64("/root_heights", t.root_heights, rd),
                    w->WriteFloat64("/feet_heights", t.feet_heights, fd), w->WriteFloat32("/map", t.map_heights, md),
                    w->SetAttribute("/map", "origin_x", t.map_origin_x), w->SetAttribute("/map", "origin_z", t.map_origin_z),
                    w->SetAttribute("/map", "cell_m", t.map_cell_m),
                    w->SetAttribute("/", "mode", t.mode),
                    w->SetAttribute("/", "variants", std::span<const std::int32_t>(variants, 1)),
                    w->SetAttribute("/", "sources", t.source_names.empty() ? std::vector<std::string>{""} : t.source_names),
                    w->SetAttribute("/", "contact_residual_before_max_m", s.contact_residual_before_max_m),
                    w->SetAttribute("/", "contact_residual_max_m", s.contact_residual_max_m),
                    w->SetAttribute("/", "penetration_max_m", s.penetration_max_m),
                    w->SetAttribute("/", "ray_retries", static_cast<double>(s.ray_retries)),
                    w->SetAttribute("/", "rays", static_cast<double>(s.rays)),
                    w->SetAttribute("/", "flat_segments", static_cast<double>(s.flat_segments))}) {
    if (!st.ok()) return st;
  }
  if (Status st = WriteMarks(w.get(), ClipFile::kTerrain, hash); !st.ok()) return st;
  return w->Commit();
}

bool ReadTerrainSummary(const std::string& path, const std::string& hash, TerrainSummary* out) {
  std::unique_ptr<formats::H5Reader> r = OpenFresh(path, ClipFile::kTerrain, hash);
  if (r == nullptr) return false;
  std::vector<std::int32_t> variants;
  std::vector<std::uint64_t> dims;
  double retries = 0, rays = 0, flat = 0;
  if (!r->GetAttribute("/", "variants", &variants).ok() || variants.size() != 1 || !r->Shape("/segments", &dims).ok() ||
      dims.size() != 2 || !r->GetAttribute("/", "contact_residual_before_max_m", &out->contact_residual_before_max_m).ok() ||
      !r->GetAttribute("/", "contact_residual_max_m", &out->contact_residual_max_m).ok() ||
      !r->GetAttribute("/", "penetration_max_m", &out->penetration_max_m).ok() ||
      !r->GetAttribute("/", "ray_retries", &retries).ok() || !r->GetAttribute("/", "rays", &rays).ok() ||
      !r->GetAttribute("/", "flat_segments", &flat).ok()) {
    return false;
  }
  out->variants = variants[0];
  out->segments = static_cast<int>(dims[0]);
  out->ray_retries = static_cast<long long>(retries);
  out->rays = static_cast<long long>(rays);
  out->flat_segments = static_cast<int>(flat);
  return true;
}

Status ReadClipTerrain(const std::string& path, ClipTerrain* t) {
  *t = ClipTerrain{};
  std::unique_ptr<formats::H5Reader> r;
  if (Status s = formats::H5Reader::Open(path, &r); !s.ok()) return s;
  std::vector<std::int32_t> segs, variants;
  std::vector<double> windows, info;
  std::vector<std::uint64_t> sd, wd, id, rd, fd, md;
  for (Status s : {r->ReadInt32("/segments", &segs, &sd), r->ReadFloat64("/window_heights", &windows, &wd),
                   r->ReadFloat64("/variants", &info, &id), r->ReadFloat64("/root_heights", &t->root_heights, &rd),
                   r->ReadFloat64("/feet_heights", &t->feet_heights, &fd), r->ReadFloat32("/map", &t->map_heights, &md),
                   r->GetAttribute("/map", "origin_x", &t->map_origin_x), r->GetAttribute("/map", "origin_z", &t->map_origin_z),
                   r->GetAttribute("/map", "cell_m", &t->map_cell_m), r->GetAttribute("/", "mode", &t->mode),
                   r->GetAttribute("/", "variants", &variants), r->GetAttribute("/", "sources", &t->source_names)}) {
    if (!s.ok()) return s;
  }
  const auto bad = [&](const std::string& what) { return Status::Error(ErrorKind::kBadInput, path + ": " + what); };
  if (sd.size() != 2 || sd[1] != 6 || variants.size() != 1 || rd.size() != 3 || fd.size() != 3 || md.size() != 3 ||
      id.size() != 3 || id[0] != sd[0] || id[2] != 8) {
    return bad("unexpected dataset shapes");
  }
  t->variants = variants[0];
  t->frames = static_cast<int>(rd[1]);
  t->map_depth = static_cast<int>(md[1]);
  t->map_width = static_cast<int>(md[2]);
  if (rd[0] != static_cast<std::uint64_t>(t->variants) || id[1] != rd[0] || fd[0] != rd[0] || fd[1] != rd[1] ||
      md[0] != rd[0]) {
    return bad("datasets disagree on variants or frames");
  }
  std::size_t offset = 0;
  for (std::size_t s = 0; s < sd[0]; ++s) {
    ClipTerrain::Segment g;
    const std::int32_t* v = segs.data() + s * 6;
    g.row_begin = v[0], g.row_end = v[1], g.window_begin = v[2], g.window_end = v[3], g.variants = v[4], g.flat = v[5] != 0;
    if (g.window_begin < 0 || g.window_end > t->frames || g.window_begin > g.window_end || g.variants < 1 ||
        g.variants > t->variants || g.row_begin < g.window_begin || g.row_end > g.window_end) {
      return bad("segment " + std::to_string(s) + " is out of range");
    }
    const std::size_t n = static_cast<std::size_t>(g.variants) * static_cast<std::size_t>(g.window_end - g.window_begin) * 3;
    if (offset + n > windows.size()) return bad("/window_heights is too short");
    t->window_heights.emplace_back(windows.begin() + static_cast<std::ptrdiff_t>(offset),
                                   windows.begin() + static_cast<std::ptrdiff_t>(offset + n));
    offset += n;
    std::vector<ClipTerrain::VariantInfo> vi;
    for (int k = 0; k < g.variants; ++k) {
      const double* x = info.data() + (s * static_cast<std::size_t>(t->variants) + static_cast<std::size_t>(k)) * 8;
      vi.push_back({static_cast<int>(x[0]), x[1], x[2], x[3], x[4], x[5], x[6], x[7]});
    }
    t->variant_info.push_back(std::move(vi));
    t->segments.push_back(g);
  }
  if (offset != windows.size()) return bad("/window_heights has extra values");
  if (t->source_names.size() == 1 && t->source_names[0].empty()) t->source_names.clear();
  return Status::Ok();
}

// ---- feature rows ------------------------------------------------------------------------------

bool ReadRowsSummary(const std::string& path, const std::string& hash, RowsSummary* out) {
  std::unique_ptr<formats::H5Reader> r = OpenFresh(path, ClipFile::kFeatures, hash);
  if (r == nullptr) return false;
  std::vector<std::uint64_t> xd, yd;
  std::vector<std::int32_t> variants;
  if (!r->Shape("/X", &xd).ok() || !r->Shape("/Y", &yd).ok() || xd.size() != 2 || yd.size() != 2 ||
      !r->GetAttribute("/", "variants", &variants).ok() || variants.size() != 1 ||
      !r->GetAttribute("/", "layout", &out->layout_json).ok()) {
    return false;
  }
  out->rows = static_cast<int>(xd[0]);
  out->x_dim = static_cast<int>(xd[1]);
  out->y_dim = static_cast<int>(yd[1]);
  out->variants = variants[0];
  return true;
}

Status WriteClipRows(const std::string& path, const std::string& hash, const ClipRows& rows, int variants) {
  std::unique_ptr<formats::H5Writer> w;
  if (Status s = formats::H5Writer::Create(path, &w); !s.ok()) return s;
  const std::uint64_t n = static_cast<std::uint64_t>(rows.count);
  const std::uint64_t xd[] = {n, static_cast<std::uint64_t>(rows.x_dim)};
  const std::uint64_t yd[] = {n, static_cast<std::uint64_t>(rows.y_dim)};
  const std::uint64_t d1[] = {n};
  const std::int32_t v[] = {variants};
  if (Status s = w->WriteFloat32("/X", rows.x, xd); !s.ok()) return s;
  if (Status s = w->WriteFloat32("/Y", rows.y, yd); !s.ok()) return s;
  if (!rows.p.empty()) {
    if (Status s = w->WriteFloat32("/P", rows.p, d1); !s.ok()) return s;
  }
  for (Status s : {w->WriteUInt32("/frame", rows.frame, d1), w->WriteUInt16("/terrain", rows.terrain, d1),
                   w->WriteUInt8("/gait", rows.gait, d1),
                   w->SetAttribute("/", "variants", std::span<const std::int32_t>(v, 1)),
                   w->SetAttribute("/", "layout", rows.layout_json)}) {
    if (!s.ok()) return s;
  }
  if (Status s = WriteMarks(w.get(), ClipFile::kFeatures, hash); !s.ok()) return s;
  return w->Commit();
}

Status ReadClipRows(const std::string& path, ClipRows* rows) {
  std::unique_ptr<formats::H5Reader> r;
  if (Status s = formats::H5Reader::Open(path, &r); !s.ok()) return s;
  std::vector<std::uint64_t> xd, yd, d;
  if (Status s = r->ReadFloat32("/X", &rows->x, &xd); !s.ok()) return s;
  if (Status s = r->ReadFloat32("/Y", &rows->y, &yd); !s.ok()) return s;
  if (xd.size() != 2 || yd.size() != 2 || xd[0] != yd[0]) {
    return Status::Error(ErrorKind::kBadInput, path + ": /X and /Y disagree");
  }
  rows->count = static_cast<int>(xd[0]);
  rows->x_dim = static_cast<int>(xd[1]);
  rows->y_dim = static_cast<int>(yd[1]);
  rows->p.clear();
  if (r->Exists("/P")) {
    if (Status s = r->ReadFloat32("/P", &rows->p, &d); !s.ok()) return s;
  }
  for (Status s : {r->ReadUInt32("/frame", &rows->frame, &d), r->ReadUInt16("/terrain", &rows->terrain, &d),
                   r->ReadUInt8("/gait", &rows->gait, &d), r->GetAttribute("/", "layout", &rows->layout_json)}) {
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

}  // namespace mocapforge::pipeline
