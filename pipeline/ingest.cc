#include "pipeline/ingest.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "features/canonical.h"
#include "features/kinematics.h"
#include "features/profile.h"
#include "features/units.h"
#include "formats/bvh.h"
#include "formats/file_io.h"
#include "formats/sha256.h"
#include "pipeline/clip_files.h"
#include "pipeline/clip_loop.h"
#include "pipeline/inputs.h"
#include "pipeline/stage_options.h"

namespace mocapforge::pipeline {
namespace fs = std::filesystem;
namespace {

struct ProfileSource {
  bool automatic = true;
  features::ProfileSpec spec;
  std::string text_sha256;
};

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// The whole per-clip computation, free of I/O except reading the input (done by the caller).
struct Work {
  std::optional<CanonicalClip> clip;
  std::optional<CanonicalClip> mirror;
  std::string reason;
};

bool AllFinite(const features::GlobalMotion& g) {
  for (const Eigen::Vector3d& p : g.position) {
    if (!p.allFinite()) return false;
  }
  return true;
}

// Conversions of CMU's captures (and other exporters) put a rest pose in front of the motion:
// frame 0 is the skeleton's T-pose, and every joint teleports between frames 0 and 1 (CMU 01_01:
// rotation channels jump by up to 154 degrees, then move at most 1.1 degrees per frame). Frame 0
// is dropped when its largest rotation change to frame 1 (wrapped to +-180) is over 30 degrees
// and over 8 times the largest change of the next two frame pairs.
double MaxRotationChange(const formats::BvhFile& file, std::size_t from) {
  double change = 0.0;
  const double* a = file.row(from);
  const double* b = file.row(from + 1);
  for (const formats::BvhJoint& j : file.joints) {
    for (std::size_t c = 0; c < j.channel_count; ++c) {
      const formats::BvhChannel ch = j.channels[c];
      if (ch == formats::BvhChannel::kXposition || ch == formats::BvhChannel::kYposition ||
          ch == formats::BvhChannel::kZposition) {
        continue;
      }
      const std::size_t k = j.first_channel + c;
      change = std::max(change, std::abs(std::remainder(b[k] - a[k], 360.0)));
    }
  }
  return change;
}

bool DropLeadingRestPose(formats::BvhFile* file) {
  if (file->frame_count < 4) return false;
  const double first = MaxRotationChange(*file, 0);
  const double next = std::max({MaxRotationChange(*file, 1), MaxRotationChange(*file, 2), 1.0});
  if (!(first > 30.0 && first > 8.0 * next)) return false;
  file->motion.erase(file->motion.begin(), file->motion.begin() + static_cast<std::ptrdiff_t>(file->channel_count));
  --file->frame_count;
  return true;
}

Work Canonicalize(const IngestOptions& o, const ProfileSource& profile_source,
                  const InputFile& input, const std::string& bytes, const std::string& sha256,
                  const std::string& settings_hash) {
  Work work;
  formats::BvhFile file;
  if (Status s = formats::ParseBvh(bytes, input.path, &file); !s.ok()) {
    work.reason = s.message();
    return work;
  }
  DropLeadingRestPose(&file);
  CanonicalClip clip;
  clip.id = input.id;
  clip.source = input.path;
  clip.source_sha256 = sha256;
  clip.settings_hash = settings_hash;
  if (Status s = features::BuildSkeleton(file, input.path, &clip.skeleton); !s.ok()) {
    work.reason = s.message();
    return work;
  }
  features::LocalMotion raw;
  features::DecodeLocalMotion(clip.skeleton, file, &raw);
  const bool z_up = o.up == formats::UpAxis::kZ;
  clip.source_up = z_up ? 'z' : 'y';

  // Profile: inferred from names and tree, or a profile file resolved against this skeleton.
  Status profile_status = profile_source.automatic
                              ? features::InferProfile(clip.skeleton, &clip.profile)
                              : features::ResolveProfile(profile_source.spec, clip.skeleton, &clip.profile);
  if (!profile_status.ok()) {
    const std::string& m = profile_status.message();
    work.reason = m.rfind(input.path, 0) == 0 ? m : input.path + ": " + m;
    return work;
  }
  int bad_joint = -1;
  if (o.mirror && !features::IsValidMirrorMap(clip.skeleton, clip.profile.mirror, &bad_joint)) {
    const auto& names = clip.skeleton.names;
    const auto& mirror = clip.profile.mirror;
    std::string where;
    if (bad_joint >= 0) {
      const int m = mirror[static_cast<std::size_t>(bad_joint)];
      const int mm = m >= 0 && m < static_cast<int>(mirror.size()) ? mirror[static_cast<std::size_t>(m)] : -1;
      where = " (joint '" + names[static_cast<std::size_t>(bad_joint)] + "' mirrors to '" +
              (m >= 0 ? names[static_cast<std::size_t>(m)] : std::string("?")) + "', " +
              (mm != bad_joint && mm >= 0 ? "which mirrors to '" + names[static_cast<std::size_t>(mm)] + "'"
                                          : std::string("whose parent is not the mirror of its parent")) +
              ")";
    }
    work.reason = input.path + ": the profile's mirror pairs do not mirror the skeleton's tree" + where +
                  "; fix [mirror] pairs in the profile or set input.mirror = false";
    return work;
  }

  // Units: explicit, or guessed from the standing height in file units.
  if (o.scale) {
    clip.metres_per_unit = *o.scale;
    clip.unit = "explicit";
  } else {
    features::GlobalMotion file_units;
    features::ForwardKinematics(clip.skeleton, raw, &file_units);
    const features::StandingHeight h =
        features::MeasureStandingHeight(clip.skeleton, file_units, z_up ? 2 : 1, &clip.profile);
    const features::UnitsGuess guess = features::GuessUnits(h.height);
    if (!guess.plausible) {
      work.reason = input.path + ": cannot guess the length unit: the standing height is " +
                    Fixed(h.height, 3) + " file units, not a human height in any known unit "
                    "(set input.scale)";
      return work;
    }
    clip.metres_per_unit = guess.unit.metres;
    clip.unit = std::string(guess.unit.name);
    clip.scale_guessed = true;
  }

  features::ToCanonicalSpace(clip.metres_per_unit, z_up, &clip.skeleton, &raw);
  clip.source_fps = features::SnapFrameRate(file.frame_time_s);
  clip.source_frames = raw.frames;
  clip.fps = o.fps;
  features::Resample(raw, clip.source_fps, clip.fps, &clip.local);
  clip.skeleton.channels.assign(clip.skeleton.names.size(), features::JointChannels{});
  clip.skeleton.channel_count = 0;

  const int required = o.required_frames;
  if (clip.local.frames < required) {
    work.reason = input.path + ": too short: " + std::to_string(clip.local.frames) + " frames at " +
                  Fixed(clip.fps, 0) + " fps (" + Fixed(clip.local.frames / clip.fps, 2) +
                  " s), the feature windows need " + std::to_string(required);
    return work;
  }
  features::ForwardKinematics(clip.skeleton, clip.local, &clip.global);
  if (!AllFinite(clip.global)) {
    work.reason = input.path + ": forward kinematics gives non-finite positions";
    return work;
  }
  clip.standing_height_m =
      features::MeasureStandingHeight(clip.skeleton, clip.global, 1, &clip.profile).height;

  if (o.mirror) {
    CanonicalClip m = clip;
    m.id = MirrorId(clip.id);
    m.mirrored = true;
    features::Mirror(clip.skeleton, clip.profile.mirror, clip.local, &m.skeleton, &m.local);
    features::ForwardKinematics(m.skeleton, m.local, &m.global);
    work.mirror = std::move(m);
  }
  work.clip = std::move(clip);
  return work;
}

IngestedClip Summary(const CanonicalClip& c, bool up_to_date) {
  IngestedClip s;
  s.id = c.id;
  s.source = c.source;
  s.ok = true;
  s.up_to_date = up_to_date;
  s.mirrored = c.mirrored;
  s.frames = c.frames();
  s.fps = c.fps;
  s.source_fps = c.source_fps;
  s.source_frames = c.source_frames;
  s.metres_per_unit = c.metres_per_unit;
  s.unit = c.unit;
  s.scale_guessed = c.scale_guessed;
  s.standing_height_m = c.standing_height_m;
  return s;
}

// Summary of an up-to-date clip from its file's attributes.
bool SummaryFromFile(const std::string& path, IngestedClip* out) {
  CanonicalClip c;
  if (!ReadClipHeader(path, &c).ok()) return false;
  *out = Summary(c, true);
  return true;
}

}  // namespace

int RequiredFrames(const formats::Config& config) {
  const double fps = config.input.fps;
  const int second = static_cast<int>(std::lround(fps));
  const int step = static_cast<int>(std::lround(fps / 6.0));
  const int back = std::max(second, config.features.past_frames.empty()
                                        ? 0
                                        : config.features.past_frames.back() + 1);
  // Samples at i - 6*step ... i + 5*step, and one frame more for T_{i+1}.
  return back + 5 * step + 2;
}

namespace {

// Everything the per-input work needs, set up once.
struct IngestSetup {
  IngestOptions options;
  std::vector<InputFile> inputs;
  ProfileSource profile;
  std::string settings_hash;
};

Status SetUp(const formats::Config& config, const RunOptions& options, IngestSetup* setup) {
  setup->options = StageOptionsFor(config).ingest;
  std::vector<std::string> unmatched;
  std::vector<InputFile>& inputs = setup->inputs;
  inputs = ExpandInputs(config.input.files, config.config_dir, &unmatched);
  if (options.partitioned()) {
    std::erase_if(inputs, [&](const InputFile& in) {
      return PartitionOf(in.id, options.partition_count) != options.partition_index;
    });
  }
  for (const std::string& pattern : unmatched) {
    std::fprintf(stderr, "mocapforge: warning: input.files pattern '%s' matches no file\n", pattern.c_str());
  }
  if (inputs.empty() && !options.partitioned()) {
    return Status::Error(ErrorKind::kConfig, "input.files: no input files match");
  }
  ProfileSource& profile = setup->profile;
  const std::string& profile_path = setup->options.profile;
  if (profile_path != "auto") {
    profile.automatic = false;
    std::string text;
    if (Status s = formats::ReadFileInto(profile_path, &text); !s.ok()) {
      return Status::Error(ErrorKind::kConfig, "input.profile: " + s.message());
    }
    if (Status s = features::ParseProfileSpec(text, profile_path, &profile.spec); !s.ok()) {
      return s;
    }
    profile.text_sha256 = formats::Sha256Hex(text);
  }
  setup->settings_hash = IngestSettingsHash(setup->options, profile.text_sha256);

  std::error_code ec;
  fs::create_directories(config.output.work + "/clips", ec);
  if (ec) {
    return Status::Error(ErrorKind::kIo, config.output.work + ": cannot create the work directory: " + ec.message());
  }
  return formats::WriteFileAtomic(config.output.work + "/config.toml", formats::ToToml(config));
}

// The summaries of an input's clip (and mirror) when their files are up to date for these
// bytes and settings; empty when anything has to be redone. Under the HDF5 lock.
std::vector<IngestedClip> FreshClips(const formats::Config& config, const InputFile& input, const std::string& sha256,
                                     const std::string& settings_hash) {
  std::vector<std::string> paths = {ClipPath(config.output.work, input.id)};
  if (config.input.mirror) paths.push_back(ClipPath(config.output.work, MirrorId(input.id)));
  std::vector<IngestedClip> out;
  for (const std::string& path : paths) {
    std::string old_sha, old_settings;
    if (!ReadClipHashes(path, &old_sha, &old_settings) || old_sha != sha256 || old_settings != settings_hash) return {};
  }
  for (const std::string& path : paths) {
    IngestedClip c;
    if (!SummaryFromFile(path, &c)) return {};
    out.push_back(c);
  }
  // The clip records its source: a moved input is redone so later stages look for annotation
  // files in the right place.
  if (out[0].source != input.path) return {};
  return out;
}

// One input: its clip and mirror up to date, or computed and written, or skipped.
void IngestOne(const formats::Config& config, const RunOptions& options, const IngestSetup& setup,
               const InputFile& input, std::string* bytes, std::vector<IngestedClip>* out) {
  auto skip = [&](const std::string& reason) {
    IngestedClip c;
    c.id = input.id;
    c.source = input.path;
    c.reason = reason;
    out->push_back(c);
  };
  if (!input.exists) return skip(input.path + ": no such file");
  if (Status s = formats::ReadFileInto(input.path, bytes); !s.ok()) return skip(s.message());
  const std::string sha256 = formats::Sha256Hex(*bytes);
  const std::string path = ClipPath(config.output.work, input.id);
  const std::string mirror_path = ClipPath(config.output.work, MirrorId(input.id));
  if (!options.force) {
    *out = Serialised([&] {
      std::vector<IngestedClip> fresh = FreshClips(config, input, sha256, setup.settings_hash);
      if (!fresh.empty() && !config.input.mirror) std::remove(mirror_path.c_str());  // mirroring was turned off
      return fresh;
    });
    if (!out->empty()) return;
  }
  Work work = Canonicalize(setup.options, setup.profile, input, *bytes, sha256, setup.settings_hash);
  if (!work.clip) return skip(work.reason);
  const Status write_status = Serialised([&] {
    Status s = WriteClip(*work.clip, path);
    if (s.ok() && work.mirror) s = WriteClip(*work.mirror, mirror_path);
    if (s.ok() && !work.mirror) std::remove(mirror_path.c_str());
    return s;
  });
  if (!write_status.ok()) return skip(write_status.message());
  out->push_back(Summary(*work.clip, false));
  if (work.mirror) out->push_back(Summary(*work.mirror, false));
}

nlohmann::json ReportFields(const IngestedClip& c) {
  if (!c.ok) return nlohmann::json();
  return {{"frames", c.frames},
          {"fps", c.fps},
          {"source_fps", c.source_fps},
          {"source_frames", c.source_frames},
          {"mirrored", c.mirrored},
          {"metres_per_unit", c.metres_per_unit},
          {"unit", c.unit},
          {"scale_guessed", c.scale_guessed},
          {"standing_height_m", c.standing_height_m},
          {"up_to_date", c.up_to_date}};
}

}  // namespace

Status RunIngest(const formats::Config& config, const RunOptions& options, IngestResult* result) {
  const auto start = std::chrono::steady_clock::now();
  *result = IngestResult{};
  IngestSetup setup;
  if (Status s = SetUp(config, options, &setup); !s.ok()) return s;
  // Progress in clips (an input gives its clip and, with input.mirror, its mirror image).
  const ClipLoopSpec spec{"ingest", config.input.mirror ? 2 : 1, true};
  std::vector<std::string> buffers(static_cast<std::size_t>(LoopThreads(options)));  // one read buffer per thread
  std::vector<IngestedClip> outcomes;
  const Status s = ForEachClip<IngestedClip>(
      options, spec, static_cast<int>(setup.inputs.size()),
      [&](int i, int thread, std::vector<IngestedClip>* out) {
        IngestOne(config, options, setup, setup.inputs[static_cast<std::size_t>(i)],
                  &buffers[static_cast<std::size_t>(thread)], out);
        return Status::Ok();
      },
      &outcomes);
  if (!s.ok()) return s;
  return FinishClipStage(options, {WorkReportPath(config, options), "ingest", true}, std::move(outcomes),
                         ReportFields, nlohmann::json::object(), start, result);
}

}  // namespace mocapforge::pipeline
