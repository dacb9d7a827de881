#include "pipeline/label.h"

#include <fnmatch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>

#include "features/contacts.h"
#include "features/gait.h"
#include "features/phase.h"
#include "features/rows.h"
#include "formats/annotations.h"
#include "formats/file_io.h"
#include "formats/sha256.h"
#include "pipeline/clip_files.h"
#include "pipeline/clip_loop.h"
#include "pipeline/inputs.h"

namespace mocapforge::pipeline {
namespace {

// An annotation file beside the BVH: its text and hash, when it exists.
struct Annotation {
  bool present = false;
  std::string text;
  std::string sha256;
};

Annotation ReadAnnotation(const std::string& bvh_path, std::string_view extension) {
  Annotation a;
  const std::string path = formats::AnnotationPath(bvh_path, extension);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return a;
  if (!formats::ReadFileInto(path, &a.text).ok()) return a;
  a.present = true;
  a.sha256 = formats::Sha256Hex(a.text);
  return a;
}

// The gait_overrides entry for a source path: the longest matching glob (ties: byte order,
// which is the order of the sorted list).
const formats::GaitOverride* MatchOverride(const LabelOptions& labels, const std::string& source) {
  const formats::GaitOverride* best = nullptr;
  const std::string name = std::filesystem::path(source).filename().string();
  for (const formats::GaitOverride& o : labels.gait_overrides) {
    const bool with_dir = o.pattern.find('/') != std::string::npos;
    const std::string& subject = with_dir ? source : name;
    if (::fnmatch(o.pattern.c_str(), subject.c_str(), with_dir ? FNM_PATHNAME : 0) != 0) continue;
    if (best == nullptr || o.pattern.size() > best->pattern.size()) best = &o;
  }
  return best;
}

struct ClipInputs {
  Annotation gait_file, labels_csv, phase_file;
  const formats::GaitOverride* override_entry = nullptr;
};

std::string LabelsHashOf(const CanonicalClip& clip, const LabelOptions& labels, const ClipInputs& in) {
  const std::string override_entry =
      in.override_entry ? in.override_entry->pattern + ":" + std::string(formats::ToString(in.override_entry->gait)) : "";
  return LabelsHash(labels, {clip.source_sha256, clip.settings_hash, clip.mirrored}, override_entry,
                    in.gait_file.sha256 + "," + in.labels_csv.sha256 + "," + in.phase_file.sha256);
}

// The four contact joints, hips and head of a clip, frame-major (world positions, metres).
struct Joints {
  std::vector<Eigen::Vector3d> feet;  // [frames * 4]
  std::vector<Eigen::Vector3d> hips, head;
};

Joints JointsOf(const CanonicalClip& clip) {
  const int frames = clip.frames();
  const std::array<int, 4> cj = clip.profile.contact_joints();
  Joints j;
  j.feet.resize(static_cast<std::size_t>(frames) * 4);
  j.hips.resize(static_cast<std::size_t>(frames));
  j.head.resize(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    for (int k = 0; k < 4; ++k) {
      j.feet[static_cast<std::size_t>(f * 4 + k)] = clip.global.position[clip.global.index(f, cj[static_cast<std::size_t>(k)])];
    }
    j.hips[static_cast<std::size_t>(f)] = clip.global.position[clip.global.index(f, clip.profile.hips.index)];
    j.head[static_cast<std::size_t>(f)] = clip.global.position[clip.global.index(f, clip.profile.head.index)];
  }
  return j;
}

// What the rules give without any annotation: contacts (and their diagnostics), automatic gait.
struct Automatic {
  std::vector<float> contacts;  // [frames * 4]
  features::ContactDiagnostics diagnostics;
  std::vector<float> gait;      // [frames * 5]
};

Automatic ComputeAutomatic(const CanonicalClip& clip, const LabelOptions& labels) {
  const int frames = clip.frames();
  const Joints j = JointsOf(clip);
  Automatic a;
  features::DetectContacts(j.feet, {}, frames, clip.fps, labels.contacts, &a.contacts, &a.diagnostics);
  features::GaitInputs gi;
  gi.frames = frames;
  gi.fps = clip.fps;
  gi.hips = j.hips;
  gi.head = j.head;
  gi.contacts = a.contacts;
  // Flat ground at the clip's floor height until the terrain stage has run.
  const std::vector<double> ground(static_cast<std::size_t>(frames),
                                   features::FlatFloorHeight(clip.global, clip.skeleton, clip.profile));
  gi.ground_m = ground;
  features::AutoGait(gi, features::GaitOptions{}, &a.gait);
  return a;
}

// The gait of a PFNN .gait file at the clip's rate, frames x 5.
Status GaitFromFile(const CanonicalClip& clip, const Annotation& file, std::vector<float>* gait) {
  std::vector<std::array<float, 8>> rows;
  if (Status st = formats::ParsePfnnGait(file.text, formats::AnnotationPath(clip.source, ".gait"), &rows); !st.ok()) {
    return st;
  }
  std::vector<float> merged;
  features::MergePfnnGait(rows, &merged);
  features::ResampleRows(merged, 5, clip.source_fps, clip.frames(), clip.fps, gait);
  return Status::Ok();
}

Status IntervalsFromFile(const CanonicalClip& clip, const Annotation& file,
                         std::vector<formats::GaitInterval>* intervals) {
  return formats::ParseLabelsCsv(file.text, formats::AnnotationPath(clip.source, ".labels.csv"), intervals);
}

// The phase of a PFNN .phase file at the clip's rate, cycles [0, 1): shifted half a cycle for a
// mirror, whose feet swap.
Status PhaseFromFile(const CanonicalClip& clip, const Annotation& file, std::vector<double>* phase) {
  std::vector<double> cycles;
  if (Status st = formats::ParsePfnnPhase(file.text, formats::AnnotationPath(clip.source, ".phase"), &cycles); !st.ok()) {
    return st;
  }
  std::vector<float> as_float(cycles.begin(), cycles.end());
  std::vector<float> resampled;
  features::ResampleRows(as_float, 1, clip.source_fps, clip.frames(), clip.fps, &resampled);
  phase->resize(resampled.size());
  for (std::size_t f = 0; f < resampled.size(); ++f) {
    const double p = static_cast<double>(resampled[f]) + (clip.mirrored ? 0.5 : 0.0);
    (*phase)[f] = p - std::floor(p);
  }
  return Status::Ok();
}

struct Computed {
  ClipLabels labels;
  LabelsSummary summary;
  std::string error;
};

// Everything but I/O: contacts, gait, phase of one clip.
Computed Compute(const CanonicalClip& clip, const LabelOptions& labels, const ClipInputs& in) {
  Computed out;
  LabelsSummary& s = out.summary;
  ClipLabels& L = out.labels;
  const int frames = clip.frames();
  L.frames = frames;

  Automatic automatic = ComputeAutomatic(clip, labels);
  L.contacts = std::move(automatic.contacts);
  s.duty_factor = automatic.diagnostics.duty_factor;
  s.planted_clearance_m = automatic.diagnostics.planted_clearance_m;
  s.slow_but_lifted_frames = automatic.diagnostics.slow_but_lifted_frames;

  // Gait: annotation files, then the per-file override, else automatic (DESIGN.md section 3);
  // labels.gait = "<label>" gives every moving frame that label.
  if (labels.gait) {
    L.gait = automatic.gait;
    features::OverrideMovingFrames(*labels.gait, &L.gait);
    s.gait_source = "config";
  } else if (in.gait_file.present) {
    if (Status st = GaitFromFile(clip, in.gait_file, &L.gait); !st.ok()) {
      out.error = st.message();
      return out;
    }
    s.gait_source = "gait-file";
  } else if (in.labels_csv.present) {
    std::vector<formats::GaitInterval> intervals;
    if (Status st = IntervalsFromFile(clip, in.labels_csv, &intervals); !st.ok()) {
      out.error = st.message();
      return out;
    }
    features::GaitFromIntervals(intervals, frames, clip.fps, automatic.gait, &L.gait);
    s.gait_source = "labels-csv";
  } else if (in.override_entry) {
    L.gait = automatic.gait;
    features::OverrideMovingFrames(in.override_entry->gait, &L.gait);
    s.gait_source = "override";
  } else {
    L.gait = std::move(automatic.gait);
    s.gait_source = "auto";
  }
  std::array<int, 5> counts{};
  for (int f = 0; f < frames; ++f) {
    ++counts[static_cast<std::size_t>(features::DominantGait(std::span<const float>(L.gait).subspan(static_cast<std::size_t>(f) * 5, 5)))];
  }
  for (int c = 0; c < 5; ++c) s.gait_share[static_cast<std::size_t>(c)] = static_cast<double>(counts[static_cast<std::size_t>(c)]) / frames;

  // Phase: the .phase file, else from the contacts.
  if (in.phase_file.present) {
    if (Status st = PhaseFromFile(clip, in.phase_file, &L.phase); !st.ok()) {
      out.error = st.message();
      return out;
    }
    features::PhaseDelta(L.phase, &L.dphase);
    s.phase_source = "phase-file";
  } else {
    features::PhaseFromContacts(L.contacts, frames, clip.fps, features::PhaseOptions{}, &L.phase, &L.dphase);
    s.phase_source = "contacts";
  }
  s.frames = frames;
  return out;
}

// The summary of an up-to-date labels file, or false when it is missing or stale.
bool FreshSummary(const std::string& path, const std::string& hash, LabelledClip* out) {
  if (!ReadLabelsSummary(path, hash, out)) return false;
  out->ok = true;
  out->up_to_date = true;
  return true;
}

}  // namespace

namespace {

// One clip: its labels up to date, or computed and written, or skipped.
LabelledClip LabelOne(const formats::Config& config, const RunOptions& options, const LabelOptions& labels,
                      const IngestedClip& c) {
  LabelledClip out;
  out.id = c.id;
  out.source = c.source;
  const std::string clip_path = ClipPath(config.output.work, c.id);
  const std::string path = LabelsPath(config.output.work, c.id);
  ClipInputs in;
  in.gait_file = ReadAnnotation(c.source, ".gait");
  in.labels_csv = ReadAnnotation(c.source, ".labels.csv");
  in.phase_file = ReadAnnotation(c.source, ".phase");
  in.override_entry = MatchOverride(labels, c.source);

  CanonicalClip clip;
  bool fresh = false;
  std::string hash;
  ClipLabels old;
  bool have_old = false;
  const Status read_status = Serialised([&] {
    // The hash needs the clip's attributes only; the motion is read when there is work.
    Status s = ReadClipHeader(clip_path, &clip);
    if (!s.ok()) return s;
    hash = LabelsHashOf(clip, labels, in);
    fresh = !options.force && FreshSummary(path, hash, &out);
    if (fresh) return s;
    have_old = ReadLabels(path, &old).ok();
    return ReadClip(clip_path, &clip);
  });
  if (!read_status.ok()) {
    out.reason = read_status.message();
    return out;
  }
  if (fresh) return out;
  Computed computed = Compute(clip, labels, in);
  if (!computed.error.empty()) {
    out.reason = computed.error;
    return out;
  }
  static_cast<LabelsSummary&>(out) = computed.summary;
  out.ok = true;
  if (have_old && old.frames == computed.labels.frames) {
    int changed = 0;
    for (std::size_t k = 0; k < old.contacts.size(); ++k) changed += old.contacts[k] != computed.labels.contacts[k];
    out.contact_frames_changed = changed;
  }
  const Status write_status = Serialised([&] { return WriteLabels(path, hash, computed.labels, out); });
  if (!write_status.ok()) {
    out.ok = false;
    out.reason = write_status.message();
  }
  return out;
}

nlohmann::json ReportFields(const LabelledClip& c) {
  if (!c.ok) return nlohmann::json::object();
  return {{"frames", c.frames},
          {"duty_factor", {{"left_heel", c.duty_factor[0]}, {"left_toe", c.duty_factor[1]},
                           {"right_heel", c.duty_factor[2]}, {"right_toe", c.duty_factor[3]}}},
          {"planted_clearance_m", c.planted_clearance_m},
          {"velocity_only_extra_frames", c.slow_but_lifted_frames},
          {"gait_share", {{"stand", c.gait_share[0]}, {"walk", c.gait_share[1]}, {"jog", c.gait_share[2]},
                          {"jump", c.gait_share[3]}, {"crouch", c.gait_share[4]}}},
          {"gait_source", c.gait_source},
          {"phase_source", c.phase_source},
          {"up_to_date", c.up_to_date}};
}

// The ok clips of `clips`, in order.
template <class Clip>
std::vector<const Clip*> OkClips(const std::vector<Clip>& clips) {
  std::vector<const Clip*> ok;
  for (const Clip& c : clips) {
    if (c.ok) ok.push_back(&c);
  }
  return ok;
}

}  // namespace

Status RunLabel(const formats::Config& config, const RunOptions& options,
                const std::vector<IngestedClip>& ingested, const ContactOverrides& overrides,
                LabelResult* result) {
  const auto start = std::chrono::steady_clock::now();
  *result = LabelResult{};
  const LabelOptions labels = StageOptionsFor(config, overrides).label;
  const std::vector<const IngestedClip*> todo = OkClips(ingested);
  std::vector<LabelledClip> outcomes;
  const Status s = ForEachClip<LabelledClip>(
      options, {"label"}, static_cast<int>(todo.size()),
      [&](int i, int, std::vector<LabelledClip>* out) {
        out->push_back(LabelOne(config, options, labels, *todo[static_cast<std::size_t>(i)]));
        return Status::Ok();
      },
      &outcomes);
  if (!s.ok()) return s;
  const features::ContactOptions& c = labels.contacts;
  const nlohmann::json extra = {{"contact_velocity_mps", c.heel.velocity_mps},
                                {"contact_height_m", c.heel.height_m},
                                {"contact_velocity_toe_mps", c.toe.velocity_mps},
                                {"contact_height_toe_m", c.toe.height_m},
                                {"min_contact_s", c.min_contact_s},
                                {"min_gap_s", c.min_gap_s}};
  return FinishClipStage(options, {WorkReportPath(config, options), "labels", false}, std::move(outcomes),
                         ReportFields, extra, start, result);
}

double MeanPhaseDifference(std::span<const double> a, std::span<const double> b) {
  const std::size_t n = std::min(a.size(), b.size());
  if (n == 0) return 0.0;
  double sum = 0.0;
  for (std::size_t f = 0; f < n; ++f) {
    double d = std::fabs(a[f] - b[f]);
    d -= std::floor(d);
    sum += std::min(d, 1.0 - d);
  }
  return sum / static_cast<double>(n);
}

Status EvaluateLabels(const formats::Config& config, const RunOptions& options,
                      const std::vector<IngestedClip>& ingested, LabelEvaluation* result) {
  *result = LabelEvaluation{};
  const LabelOptions label_options = StageOptionsFor(config).label;
  const std::vector<const IngestedClip*> todo = OkClips(ingested);
  const int n = static_cast<int>(todo.size());
  result->clips.resize(static_cast<std::size_t>(n));
  // Per clip, the compared rows, concatenated afterwards in clip order for the totals.
  std::vector<std::vector<float>> predicted(static_cast<std::size_t>(n)), reference(static_cast<std::size_t>(n));
  RunClipLoop(options, {"label --eval"}, n, [&](int i, int) {
    const IngestedClip& c = *todo[static_cast<std::size_t>(i)];
    ClipEvaluation& e = result->clips[static_cast<std::size_t>(i)];
    e.id = c.id;
    e.source = c.source;
    const Annotation gait_file = ReadAnnotation(c.source, ".gait");
    const Annotation labels_csv = ReadAnnotation(c.source, ".labels.csv");
    const Annotation phase_file = ReadAnnotation(c.source, ".phase");
    if (gait_file.present) {
      e.gait_reference = "gait-file";
    } else if (labels_csv.present) {
      e.gait_reference = "labels-csv";
    }
    e.phase_reference = phase_file.present;
    if (!e.annotated()) {
      e.ok = true;
      return;
    }
    CanonicalClip clip;
    const Status read_status = Serialised([&] { return ReadClip(ClipPath(config.output.work, c.id), &clip); });
    if (!read_status.ok()) {
      e.reason = read_status.message();
      return;
    }
    const int frames = clip.frames();
    e.frames = frames;
    const Automatic automatic = ComputeAutomatic(clip, label_options);

    std::vector<float>& pred = predicted[static_cast<std::size_t>(i)];
    std::vector<float>& ref = reference[static_cast<std::size_t>(i)];
    if (gait_file.present) {
      if (Status st = GaitFromFile(clip, gait_file, &ref); !st.ok()) {
        e.reason = st.message();
        return;
      }
      pred = automatic.gait;
    } else if (labels_csv.present) {
      std::vector<formats::GaitInterval> intervals;
      if (Status st = IntervalsFromFile(clip, labels_csv, &intervals); !st.ok()) {
        e.reason = st.message();
        return;
      }
      // Only the frames an interval covers (the rule of features::GaitFromIntervals).
      std::vector<float> labelled;
      features::GaitFromIntervals(intervals, frames, clip.fps, {}, &labelled);
      constexpr double kSlack = 1e-9;
      for (int f = 0; f < frames; ++f) {
        const double t = static_cast<double>(f) / clip.fps;
        bool covered = false;
        for (const formats::GaitInterval& iv : intervals) {
          covered = covered || (t >= iv.start_s - kSlack && t < iv.end_s - kSlack);
        }
        if (!covered) return;
        const std::size_t row = static_cast<std::size_t>(f) * 5;
        pred.insert(pred.end(), automatic.gait.begin() + static_cast<std::ptrdiff_t>(row),
                    automatic.gait.begin() + static_cast<std::ptrdiff_t>(row + 5));
        ref.insert(ref.end(), labelled.begin() + static_cast<std::ptrdiff_t>(row),
                   labelled.begin() + static_cast<std::ptrdiff_t>(row + 5));
      }
    }
    e.gait_frames = static_cast<int>(ref.size() / 5);
    if (!e.gait_reference.empty()) e.gait = features::EvaluateGait(pred, ref, e.gait_frames);

    if (phase_file.present) {
      std::vector<double> ref_phase, phase, dphase;
      if (Status st = PhaseFromFile(clip, phase_file, &ref_phase); !st.ok()) {
        e.reason = st.message();
        pred.clear();
        ref.clear();
        return;
      }
      features::PhaseFromContacts(automatic.contacts, frames, clip.fps, features::PhaseOptions{}, &phase, &dphase);
      e.phase_frames = frames;
      e.phase_mean_abs_diff_cycles = MeanPhaseDifference(phase, ref_phase);
    }
    e.ok = true;
  });

  std::vector<float> all_pred, all_ref;
  double phase_sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const ClipEvaluation& e = result->clips[static_cast<std::size_t>(i)];
    if (!e.ok) continue;
    if (!e.gait_reference.empty()) {
      ++result->gait_clips;
      const std::vector<float>& p = predicted[static_cast<std::size_t>(i)];
      const std::vector<float>& r = reference[static_cast<std::size_t>(i)];
      all_pred.insert(all_pred.end(), p.begin(), p.end());
      all_ref.insert(all_ref.end(), r.begin(), r.end());
    }
    if (e.phase_reference) {
      ++result->phase_clips;
      result->phase_frames += e.phase_frames;
      phase_sum += e.phase_mean_abs_diff_cycles * e.phase_frames;
    }
  }
  result->gait_frames = static_cast<int>(all_ref.size() / 5);
  result->gait = features::EvaluateGait(all_pred, all_ref, result->gait_frames);
  result->phase_mean_abs_diff_cycles = result->phase_frames > 0 ? phase_sum / result->phase_frames : 0.0;
  return Status::Ok();
}

// ---- Exposed for `mocapforge eval` --------------------------------------------------------
AutomaticLabels ComputeAutomaticLabels(const CanonicalClip& clip, const LabelOptions& labels) {
  Automatic a = ComputeAutomatic(clip, labels);
  return {std::move(a.contacts), a.diagnostics, std::move(a.gait)};
}

}  // namespace mocapforge::pipeline
