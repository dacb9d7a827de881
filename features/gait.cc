// Gait labels. The PFNN merge follows Holden et al. 2017's generate_database.py (jog + run,
// crouch + crawl); the crouch ramp on head height is its "adjust crouching gait value" made
// relative to the standing head height instead of fixed centimetres. The automatic rules are
// ours and documented in docs/gait.md.
#include "features/gait.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <string>

namespace mocapforge::features {
namespace {

constexpr int kStand = static_cast<int>(formats::GaitClass::kStand);
constexpr int kWalk = static_cast<int>(formats::GaitClass::kWalk);
constexpr int kJog = static_cast<int>(formats::GaitClass::kJog);
constexpr int kJump = static_cast<int>(formats::GaitClass::kJump);
constexpr int kCrouch = static_cast<int>(formats::GaitClass::kCrouch);
constexpr std::size_t kWidth = kGaitClasses;

std::size_t Index(int frame, int column) {
  return static_cast<std::size_t>(frame) * kWidth + static_cast<std::size_t>(column);
}

// 0 at or below lo, 1 at or above hi, linear between (lo < hi).
double Ramp(double x, double lo, double hi) {
  if (x <= lo) return 0.0;
  if (x >= hi) return 1.0;
  return (x - lo) / (hi - lo);
}

// Gaussian filter with sigma in frames, truncated at 4 sigma, edges repeat the end values
// (scipy.ndimage.gaussian_filter1d with mode='nearest', as PFNN smooths its facing).
// in and out must not alias.
void GaussianSmooth(std::span<const double> in, double sigma_frames, std::span<double> out) {
  assert(in.size() == out.size());
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(in.size());
  if (n == 0) return;
  if (!(sigma_frames > 1e-3)) {
    std::copy(in.begin(), in.end(), out.begin());
    return;
  }
  const std::ptrdiff_t radius = static_cast<std::ptrdiff_t>(std::ceil(4.0 * sigma_frames));
  std::vector<double> kernel(static_cast<std::size_t>(2 * radius + 1));
  double total = 0.0;
  for (std::ptrdiff_t k = -radius; k <= radius; ++k) {
    const double x = static_cast<double>(k) / sigma_frames;
    const double w = std::exp(-0.5 * x * x);
    kernel[static_cast<std::size_t>(k + radius)] = w;
    total += w;
  }
  for (double& w : kernel) w /= total;
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    double sum = 0.0;
    for (std::ptrdiff_t k = -radius; k <= radius; ++k) {
      const std::ptrdiff_t j = std::clamp<std::ptrdiff_t>(i + k, 0, n - 1);
      sum += kernel[static_cast<std::size_t>(k + radius)] * in[static_cast<std::size_t>(j)];
    }
    out[static_cast<std::size_t>(i)] = sum;
  }
}

// Linear-interpolated percentile p in [0, 1] (numpy's default); values is reordered.
double Percentile(std::vector<double>* values, double p) {
  assert(!values->empty());
  std::sort(values->begin(), values->end());
  const double pos = p * static_cast<double>(values->size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values->size() - 1);
  const double t = pos - static_cast<double>(lo);
  return (*values)[lo] + t * ((*values)[hi] - (*values)[lo]);
}

// Writes `row` normalised to sum 1 (stand one-hot when its sum is not positive).
void WriteNormalised(const double* row, float* out) {
  double sum = 0.0;
  for (std::size_t k = 0; k < kWidth; ++k) sum += row[k];
  if (!(sum > 0.0)) {
    for (std::size_t k = 0; k < kWidth; ++k) out[k] = 0.0f;
    out[kStand] = 1.0f;
    return;
  }
  for (std::size_t k = 0; k < kWidth; ++k) out[k] = static_cast<float>(row[k] / sum);
}

int SecondsToFrames(double seconds, double fps) {
  return static_cast<int>(std::lround(seconds * fps));
}

void AddIssue(std::string* issues, const char* member, const std::string& expected) {
  if (!issues->empty()) *issues += '\n';
  *issues += "gait.";
  *issues += member;
  *issues += ": expected ";
  *issues += expected;
}

}  // namespace

void MergePfnnGait(std::span<const std::array<float, formats::kPfnnGaitColumns>> rows,
                   std::vector<float>* gait) {
  gait->assign(rows.size() * kWidth, 0.0f);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    // PFNN columns: 0 stand, 1 walk, 2 jog, 3 run, 4 crouch, 5 jump, 6 crawl, 7 unused.
    double merged[kWidth] = {};
    merged[kStand] = static_cast<double>(r[0]);
    merged[kWalk] = static_cast<double>(r[1]);
    merged[kJog] = static_cast<double>(r[2]) + static_cast<double>(r[3]);
    merged[kJump] = static_cast<double>(r[5]);
    merged[kCrouch] = static_cast<double>(r[4]) + static_cast<double>(r[6]);
    WriteNormalised(merged, gait->data() + i * kWidth);
  }
}

void ResampleRows(std::span<const float> rows, int width, double source_fps, int frames,
                  double fps, std::vector<float>* out) {
  assert(width >= 1 && frames >= 0 && source_fps > 0.0 && fps > 0.0);
  const std::size_t w = static_cast<std::size_t>(width);
  out->assign(static_cast<std::size_t>(frames) * w, 0.0f);
  if (frames == 0) return;
  assert(!rows.empty() && rows.size() % w == 0);
  const std::size_t n = rows.size() / w;
  const double ratio = source_fps / fps;
  for (int i = 0; i < frames; ++i) {
    // The small nudge makes exact ties (0.5) go to the later row despite rounding of ratio.
    const double x = std::floor(static_cast<double>(i) * ratio + 0.5 + 1e-9);
    const std::size_t j = x >= static_cast<double>(n - 1) ? n - 1 : static_cast<std::size_t>(x);
    std::copy_n(rows.begin() + static_cast<std::ptrdiff_t>(j * w), w,
                out->begin() + static_cast<std::ptrdiff_t>(static_cast<std::size_t>(i) * w));
  }
}

void GaitFromIntervals(std::span<const formats::GaitInterval> intervals, int frames, double fps,
                       std::span<const float> fallback, std::vector<float>* gait) {
  assert(frames >= 0 && fps > 0.0);
  assert(fallback.empty() || fallback.size() == static_cast<std::size_t>(frames) * kWidth);
  constexpr double kSlack = 1e-9;  // s
  gait->assign(static_cast<std::size_t>(frames) * kWidth, 0.0f);
  for (int i = 0; i < frames; ++i) {
    const double t = static_cast<double>(i) / fps;
    int label = -1;
    for (const formats::GaitInterval& iv : intervals) {
      if (t >= iv.start_s - kSlack && t < iv.end_s - kSlack) {
        label = static_cast<int>(iv.gait);
        break;
      }
    }
    if (label >= 0) {
      (*gait)[Index(i, label)] = 1.0f;
    } else if (fallback.empty()) {
      (*gait)[Index(i, kStand)] = 1.0f;
    } else {
      std::copy_n(fallback.begin() + static_cast<std::ptrdiff_t>(Index(i, 0)), kWidth,
                  gait->begin() + static_cast<std::ptrdiff_t>(Index(i, 0)));
    }
  }
}

void OverrideMovingFrames(formats::GaitClass label, std::vector<float>* gait) {
  assert(gait->size() % kWidth == 0);
  const int target = static_cast<int>(label);
  const std::size_t rows = gait->size() / kWidth;
  for (std::size_t i = 0; i < rows; ++i) {
    float* row = gait->data() + i * kWidth;
    double sum = 0.0;
    for (std::size_t k = 0; k < kWidth; ++k) sum += static_cast<double>(row[k]);
    const double stand = sum > 0.0 ? std::clamp(static_cast<double>(row[kStand]) / sum, 0.0, 1.0) : 1.0;
    double merged[kWidth] = {};
    merged[kStand] = stand;
    merged[target] += 1.0 - stand;
    WriteNormalised(merged, row);
  }
}

Status GaitOptions::Check() const {
  std::string issues;
  auto finite = [](double v) { return std::isfinite(v); };
  if (!(finite(speed_sigma_s) && speed_sigma_s >= 0.0)) {
    AddIssue(&issues, "speed_sigma_s", "a smoothing sigma >= 0 s");
  }
  if (!(finite(stand_speed_mps) && stand_speed_mps >= 0.0)) {
    AddIssue(&issues, "stand_speed_mps", "a speed >= 0 m/s");
  }
  if (!(finite(move_speed_mps) && move_speed_mps > stand_speed_mps)) {
    AddIssue(&issues, "move_speed_mps", "a speed greater than stand_speed_mps");
  }
  if (!(finite(contact_threshold) && contact_threshold > 0.0 && contact_threshold <= 1.0)) {
    AddIssue(&issues, "contact_threshold", "a value in (0, 1]");
  }
  if (!(finite(flight_sigma_s) && flight_sigma_s > 0.0)) {
    AddIssue(&issues, "flight_sigma_s", "a window sigma > 0 s");
  }
  if (!(finite(flight_share_lo) && flight_share_lo >= 0.0 && flight_share_lo <= 1.0)) {
    AddIssue(&issues, "flight_share_lo", "a share in [0, 1]");
  }
  if (!(finite(flight_share_hi) && flight_share_hi > flight_share_lo && flight_share_hi <= 1.0)) {
    AddIssue(&issues, "flight_share_hi", "a share in (flight_share_lo, 1]");
  }
  if (!(finite(jog_speed_lo_mps) && jog_speed_lo_mps >= 0.0)) {
    AddIssue(&issues, "jog_speed_lo_mps", "a speed >= 0 m/s");
  }
  if (!(finite(jog_speed_hi_mps) && jog_speed_hi_mps > jog_speed_lo_mps)) {
    AddIssue(&issues, "jog_speed_hi_mps", "a speed greater than jog_speed_lo_mps");
  }
  if (!(finite(jump_min_airborne_s) && jump_min_airborne_s > 0.0)) {
    AddIssue(&issues, "jump_min_airborne_s", "a duration > 0 s");
  }
  if (!(finite(jump_rise_m) && jump_rise_m > 0.0)) {
    AddIssue(&issues, "jump_rise_m", "a height > 0 m");
  }
  if (!(finite(jump_max_airborne_s) && jump_max_airborne_s > jump_min_airborne_s)) {
    AddIssue(&issues, "jump_max_airborne_s", "a duration greater than jump_min_airborne_s");
  }
  if (!(finite(jump_margin_s) && jump_margin_s >= 0.0)) {
    AddIssue(&issues, "jump_margin_s", "a duration >= 0 s");
  }
  if (!(finite(run_flight_max_s) && run_flight_max_s > 0.0)) {
    AddIssue(&issues, "run_flight_max_s", "a duration > 0 s");
  }
  if (!(finite(run_stance_max_s) && run_stance_max_s > 0.0)) {
    AddIssue(&issues, "run_stance_max_s", "a duration > 0 s");
  }
  if (!(finite(crouch_full_ratio) && crouch_full_ratio > 0.0)) {
    AddIssue(&issues, "crouch_full_ratio", "a ratio > 0");
  }
  if (!(finite(crouch_none_ratio) && crouch_none_ratio > crouch_full_ratio)) {
    AddIssue(&issues, "crouch_none_ratio", "a ratio greater than crouch_full_ratio");
  }
  if (!(finite(standing_percentile) && standing_percentile >= 0.0 && standing_percentile <= 1.0)) {
    AddIssue(&issues, "standing_percentile", "a fraction in [0, 1]");
  }
  if (!(finite(standing_min_s) && standing_min_s >= 0.0)) {
    AddIssue(&issues, "standing_min_s", "a duration >= 0 s");
  }
  if (!(finite(smooth_sigma_s) && smooth_sigma_s >= 0.0)) {
    AddIssue(&issues, "smooth_sigma_s", "a smoothing sigma >= 0 s");
  }
  if (issues.empty()) return Status::Ok();
  return Status::Error(ErrorKind::kConfig, std::move(issues));
}

namespace {

// The steps of AutoGait (gait.h), in order; each fills its part of `s`.

// 1. Root speed: ground-plane hips velocity (central differences, one-sided at the ends),
//    Gaussian-smoothed per component, then its length; and how much the root moves.
void RootSpeed(const GaitInputs& in, const GaitOptions& options, GaitSignals* signals) {
  GaitSignals& s = *signals;
  const std::size_t n = static_cast<std::size_t>(in.frames);
  const double fps = in.fps;
  std::vector<double> vx(n, 0.0), vz(n, 0.0);
  for (std::size_t i = 0; i < n && n > 1; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1;
    const std::size_t b = i + 1 == n ? n - 1 : i + 1;
    const double dt = static_cast<double>(b - a) / fps;
    vx[i] = (in.hips[b].x() - in.hips[a].x()) / dt;
    vz[i] = (in.hips[b].z() - in.hips[a].z()) / dt;
  }
  std::vector<double> sx(n), sz(n);
  GaussianSmooth(vx, options.speed_sigma_s * fps, sx);
  GaussianSmooth(vz, options.speed_sigma_s * fps, sz);
  s.speed_mps.resize(n);
  s.moving.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.speed_mps[i] = std::hypot(sx[i], sz[i]);
    s.moving[i] = Ramp(s.speed_mps[i], options.stand_speed_mps, options.move_speed_mps);
  }
}

// 2a. Airborne frames: no heel or toe of either foot down.
std::vector<char> AirborneFrames(const GaitInputs& in, const GaitOptions& options) {
  const std::size_t n = static_cast<std::size_t>(in.frames);
  std::vector<char> airborne(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    bool down = false;
    for (std::size_t k = 0; k < 4; ++k) {
      down = down || static_cast<double>(in.contacts[4 * i + k]) >= options.contact_threshold;
    }
    airborne[i] = down ? 0 : 1;
  }
  return airborne;
}

// 2b. Airborne stretches: a jump (with a margin around it) or, when running, flight. Returns
//     the flight frames (airborne and not part of a jump).
std::vector<double> Jumps(const GaitInputs& in, const GaitOptions& options,
                          const std::vector<char>& airborne, GaitSignals* signals) {
  GaitSignals& s = *signals;
  const int frames = in.frames;
  const std::size_t n = static_cast<std::size_t>(frames);
  const double fps = in.fps;
  s.jump.assign(n, 0.0);
  std::vector<double> flight(n, 0.0);  // airborne and not part of a jump
  struct Stretch {
    std::size_t begin, end;  // [begin, end)
  };
  std::vector<Stretch> stretches;
  for (std::size_t a = 0; a < n;) {
    if (!airborne[a]) {
      ++a;
      continue;
    }
    std::size_t b = a;
    while (b < n && airborne[b]) ++b;
    stretches.push_back({a, b});
    a = b;
  }
  const int margin = SecondsToFrames(options.jump_margin_s, fps);
  for (std::size_t k = 0; k < stretches.size(); ++k) {
    const std::size_t a = stretches[k].begin, b = stretches[k].end;
    const double duration_s = static_cast<double>(b - a) / fps;
    const double takeoff_y = in.hips[a == 0 ? 0 : a - 1].y();
    double peak_y = takeoff_y;
    double speed_sum = 0.0;
    for (std::size_t i = a; i < b; ++i) {
      peak_y = std::max(peak_y, in.hips[i].y());
      speed_sum += s.speed_mps[i];
    }
    const bool rises = peak_y - takeoff_y >= options.jump_rise_m;
    // Grounded frames on either side, as far as the clip shows them.
    const std::size_t grounded_before = k == 0 ? a : a - stretches[k - 1].end;
    const std::size_t grounded_after = k + 1 == stretches.size() ? n - b : stretches[k + 1].begin - b;
    const double stance_max_frames = options.run_stance_max_s * fps;
    const bool running = duration_s <= options.run_flight_max_s &&
                         speed_sum / static_cast<double>(b - a) >= options.jog_speed_hi_mps &&
                         static_cast<double>(grounded_before) <= stance_max_frames &&
                         static_cast<double>(grounded_after) <= stance_max_frames;
    const bool jump = duration_s <= options.jump_max_airborne_s &&
                      (rises || (duration_s > options.jump_min_airborne_s && !running));
    if (jump) {
      const std::ptrdiff_t lo = std::max<std::ptrdiff_t>(0, static_cast<std::ptrdiff_t>(a) - margin);
      const std::ptrdiff_t hi =
          std::min<std::ptrdiff_t>(frames, static_cast<std::ptrdiff_t>(b) + margin);
      for (std::ptrdiff_t i = lo; i < hi; ++i) s.jump[static_cast<std::size_t>(i)] = 1.0;
    } else {
      for (std::size_t i = a; i < b; ++i) flight[i] = 1.0;
    }
  }

  return flight;
}

// 3. Flight phases while moving fast: jog.
void Jog(const GaitInputs& in, const GaitOptions& options, const std::vector<double>& flight,
         GaitSignals* signals) {
  GaitSignals& s = *signals;
  const std::size_t n = static_cast<std::size_t>(in.frames);
  const double fps = in.fps;
  s.flight_share.resize(n);
  GaussianSmooth(flight, options.flight_sigma_s * fps, s.flight_share);
  s.jog.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.jog[i] = Ramp(s.flight_share[i], options.flight_share_lo, options.flight_share_hi) *
               Ramp(s.speed_mps[i], options.jog_speed_lo_mps, options.jog_speed_hi_mps);
  }
}

// 4. Crouch: head height over the standing head height (given, else a percentile of the
//    grounded standing frames).
void Crouch(const GaitInputs& in, const GaitOptions& options, const std::vector<char>& airborne,
            GaitSignals* signals) {
  GaitSignals& s = *signals;
  const std::size_t n = static_cast<std::size_t>(in.frames);
  const double fps = in.fps;
  std::vector<double> head_m(n);
  for (std::size_t i = 0; i < n; ++i) {
    head_m[i] = in.head[i].y() - (in.ground_m.empty() ? 0.0 : in.ground_m[i]);
  }
  double standing = in.standing_head_height_m;
  if (!(standing > 0.0)) {
    std::vector<double> pool;
    for (std::size_t i = 0; i < n; ++i) {
      if (!airborne[i] && s.speed_mps[i] <= options.stand_speed_mps) pool.push_back(head_m[i]);
    }
    if (static_cast<double>(pool.size()) / fps < options.standing_min_s || pool.empty()) {
      pool.clear();
      for (std::size_t i = 0; i < n; ++i) {
        if (!airborne[i]) pool.push_back(head_m[i]);
      }
      if (pool.empty()) pool = head_m;
    }
    standing = Percentile(&pool, options.standing_percentile);
  }
  s.standing_head_height_m = standing;
  s.crouch.assign(n, 0.0);
  if (standing > 0.0) {
    for (std::size_t i = 0; i < n; ++i) {
      s.crouch[i] =
          1.0 - Ramp(head_m[i] / standing, options.crouch_full_ratio, options.crouch_none_ratio);
    }
  }
}

// 5. Combine, smooth each column, renormalise.
void Combine(const GaitSignals& s, const GaitOptions& options, double fps, std::vector<float>* gait) {
  const std::size_t n = s.jump.size();
  std::vector<std::vector<double>> column(kWidth, std::vector<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const double jump = s.jump[i];
    const double crouch = (1.0 - jump) * s.crouch[i];
    const double upright = (1.0 - jump) * (1.0 - s.crouch[i]);
    column[kStand][i] = upright * (1.0 - s.moving[i]);
    column[kWalk][i] = upright * s.moving[i] * (1.0 - s.jog[i]);
    column[kJog][i] = upright * s.moving[i] * s.jog[i];
    column[kJump][i] = jump;
    column[kCrouch][i] = crouch;
  }
  std::vector<double> smoothed(n);
  std::vector<double> rows(n * kWidth);
  for (std::size_t k = 0; k < kWidth; ++k) {
    GaussianSmooth(column[k], options.smooth_sigma_s * fps, smoothed);
    for (std::size_t i = 0; i < n; ++i) rows[i * kWidth + k] = smoothed[i];
  }
  for (std::size_t i = 0; i < n; ++i) {
    WriteNormalised(rows.data() + i * kWidth, gait->data() + i * kWidth);
  }
}

}  // namespace

void AutoGait(const GaitInputs& in, const GaitOptions& options, std::vector<float>* gait,
              GaitSignals* signals) {
  const int frames = in.frames;
  assert(frames >= 0 && in.fps > 0.0);
  const std::size_t n = static_cast<std::size_t>(frames);
  assert(in.hips.size() == n && in.head.size() == n && in.contacts.size() == 4 * n);
  assert(in.ground_m.empty() || in.ground_m.size() == n);
  assert(options.Check().ok());
  gait->assign(n * kWidth, 0.0f);
  GaitSignals local;
  GaitSignals& s = signals != nullptr ? *signals : local;
  s = GaitSignals();
  if (frames == 0) return;
  RootSpeed(in, options, &s);
  const std::vector<char> airborne = AirborneFrames(in, options);
  const std::vector<double> flight = Jumps(in, options, airborne, &s);
  Jog(in, options, flight, &s);
  Crouch(in, options, airborne, &s);
  Combine(s, options, in.fps, gait);
}

int DominantGait(std::span<const float> row5) {
  assert(row5.size() >= kWidth);
  int best = 0;
  for (int k = 1; k < kGaitClasses; ++k) {
    if (row5[static_cast<std::size_t>(k)] > row5[static_cast<std::size_t>(best)]) best = k;
  }
  return best;
}

GaitEval EvaluateGait(std::span<const float> predicted, std::span<const float> reference,
                      int frames) {
  assert(frames >= 0);
  assert(predicted.size() >= static_cast<std::size_t>(frames) * kWidth);
  assert(reference.size() >= static_cast<std::size_t>(frames) * kWidth);
  GaitEval eval;
  std::array<int, kGaitClasses> hits{};
  int agree = 0;
  for (int i = 0; i < frames; ++i) {
    const int p = DominantGait(predicted.subspan(Index(i, 0), kWidth));
    const int r = DominantGait(reference.subspan(Index(i, 0), kWidth));
    ++eval.predicted[static_cast<std::size_t>(p)];
    ++eval.support[static_cast<std::size_t>(r)];
    if (p == r) {
      ++hits[static_cast<std::size_t>(p)];
      ++agree;
    }
  }
  for (std::size_t k = 0; k < kWidth; ++k) {
    eval.precision[k] =
        eval.predicted[k] > 0 ? static_cast<double>(hits[k]) / eval.predicted[k] : 0.0;
    eval.recall[k] = eval.support[k] > 0 ? static_cast<double>(hits[k]) / eval.support[k] : 0.0;
  }
  eval.accuracy = frames > 0 ? static_cast<double>(agree) / frames : 0.0;
  return eval;
}

}  // namespace mocapforge::features
