// Terrain fitting kernels (terrain/terrain_fit.h), after Holden, Komura, Saito 2017, PFNN,
// section 5. The scores are PFNN's terms as means rather than sums, so that weights do not
// depend on how many frames a segment has; the residual correction is PFNN's linear RBF with
// a constant term and near-duplicate contacts merged.
#include "terrain/terrain_fit.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <unordered_map>

#include "terrain/terrain_generate.h"

namespace mocapforge::terrain {
namespace {

bool AllFinite(std::span<const Eigen::Vector2d> xz) {
  for (const Eigen::Vector2d& p : xz) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return false;
  }
  return true;
}
bool AllFinite(std::span<const double> v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

// `quota` indices of xz by farthest-point sampling (the first point, then each time the point
// farthest from every point chosen so far; ties to the smaller index), in increasing order.
// Spreads a subset over the footprints instead of over the frames: a planted foot gives
// many samples at one place.
std::vector<std::size_t> FarthestPoints(const std::vector<Eigen::Vector2d>& xz, std::size_t quota) {
  std::vector<std::size_t> chosen;
  if (quota == 0 || xz.empty()) return chosen;
  std::vector<double> distance(xz.size(), std::numeric_limits<double>::infinity());
  std::size_t next = 0;
  while (chosen.size() < quota) {
    chosen.push_back(next);
    double best = -1.0;
    for (std::size_t i = 0; i < xz.size(); ++i) {
      distance[i] = std::min(distance[i], (xz[i] - xz[next]).squaredNorm());
    }
    std::size_t arg = 0;
    for (std::size_t i = 0; i < xz.size(); ++i) {
      if (distance[i] > best) {
        best = distance[i];
        arg = i;
      }
    }
    if (best <= 0.0) break;  // every point coincides with a chosen one
    next = arg;
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

// The subset of one kind: farthest points, each weighted by the (weighted) number of points
// whose nearest chosen point it is (ties to the earlier chosen point).
void TakeSubset(const std::vector<Eigen::Vector2d>& xz, const std::vector<double>& y,
                const std::vector<double>& w, std::size_t quota,
                std::vector<Eigen::Vector2d>* out_xz, std::vector<double>* out_y,
                std::vector<double>* out_w) {
  out_xz->clear();
  out_y->clear();
  out_w->clear();
  if (quota >= xz.size()) {
    *out_xz = xz;
    *out_y = y;
    *out_w = w;
    return;
  }
  const std::vector<std::size_t> chosen = FarthestPoints(xz, quota);
  std::vector<double> weight(chosen.size(), 0.0);
  for (std::size_t i = 0; i < xz.size(); ++i) {
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < chosen.size(); ++c) {
      const double d = (xz[i] - xz[chosen[c]]).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = c;
      }
    }
    weight[best] += w.empty() ? 1.0 : w[i];
  }
  for (std::size_t c = 0; c < chosen.size(); ++c) {
    out_xz->push_back(xz[chosen[c]]);
    out_y->push_back(y[chosen[c]]);
    out_w->push_back(weight[c]);
  }
}

// Weight of point i of a kind: 1 without weights.
inline double WeightAt(const std::vector<double>& w, std::size_t i) {
  return w.empty() ? 1.0 : w[i];
}

double TotalWeight(const std::vector<double>& w, std::size_t n) {
  if (w.empty()) return static_cast<double>(n);
  double sum = 0.0;
  for (double x : w) sum += x;
  return sum;
}

// Contact part of a score: the offset aligning (weighted) mean heights, then the mean squared
// residual.
void ContactTerms(const std::vector<double>& y, const std::vector<double>& w, double mean_y,
                  double total_w, const double* h, double* offset, double* mse) {
  const std::size_t n = y.size();
  if (n == 0) {
    *offset = 0.0;
    *mse = 0.0;
    return;
  }
  double sum_h = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum_h += WeightAt(w, i) * h[i];
  *offset = mean_y - sum_h / total_w;
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = y[i] - (h[i] + *offset);
    sum_sq += WeightAt(w, i) * r * r;
  }
  *mse = sum_sq / total_w;
}

// Weighted mean of max(0, h + offset - limit)^2.
double BelowPenalty(const std::vector<double>& limit, const std::vector<double>& w, double total_w,
                    const double* h, double offset) {
  if (limit.empty()) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < limit.size(); ++i) {
    const double d = h[i] + offset - limit[i];
    // Written so that a NaN height propagates into the sum.
    sum += WeightAt(w, i) * (d > 0.0 ? d * d : (d <= 0.0 ? 0.0 : d));
  }
  return sum / total_w;
}

// Per-segment constants of the score.
struct ScoreTotals {
  double mean_contact_y = 0.0;
  double contact_w = 0.0, free_w = 0.0, airborne_w = 0.0;
};

ScoreTotals Totals(const FootSamples& feet) {
  ScoreTotals t;
  t.contact_w = TotalWeight(feet.contact_w, feet.contact_y.size());
  t.free_w = TotalWeight(feet.free_w, feet.free_y.size());
  t.airborne_w = TotalWeight(feet.airborne_w, feet.airborne_limit_y.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < feet.contact_y.size(); ++i) {
    sum += WeightAt(feet.contact_w, i) * feet.contact_y[i];
  }
  t.mean_contact_y = feet.contact_y.empty() ? 0.0 : sum / t.contact_w;
  return t;
}

PlacementScore Score(const FootSamples& feet, const ScoreTotals& t, const double* h,
                     const FitOptions& options) {
  PlacementScore s;
  const std::size_t nc = feet.contact_xz.size();
  const std::size_t nf = feet.free_xz.size();
  ContactTerms(feet.contact_y, feet.contact_w, t.mean_contact_y, t.contact_w, h, &s.offset_y,
               &s.contact_mse);
  s.free_penalty = BelowPenalty(feet.free_y, feet.free_w, t.free_w, h + nc, s.offset_y);
  s.airborne_penalty =
      BelowPenalty(feet.airborne_limit_y, feet.airborne_w, t.airborne_w, h + nc + nf, s.offset_y);
  s.score = s.contact_mse + options.free_weight * s.free_penalty +
            options.airborne_weight * s.airborne_penalty;
  if (!std::isfinite(s.score)) s.score = std::numeric_limits<double>::infinity();
  return s;
}

}  // namespace

void SourceFromPatch(const Placement& placement, std::span<const Eigen::Vector2d> xz_patch,
                     std::span<Eigen::Vector2d> xz_source) {
  const double c = std::cos(placement.yaw);
  const double s = std::sin(placement.yaw);
  for (std::size_t i = 0; i < xz_patch.size(); ++i) {
    const Eigen::Vector2d& p = xz_patch[i];
    xz_source[i] =
        Eigen::Vector2d(placement.x + c * p.x() + s * p.y(), placement.z - s * p.x() + c * p.y());
  }
}

Status SamplePatches(std::span<const SourceExtent> extents, int count, double patch_size_m,
                     std::uint64_t seed, std::vector<Placement>* out) {
  out->clear();
  if (count < 0) return Status::Error(ErrorKind::kConfig, "patch count must be >= 0");
  if (!(patch_size_m > 0.0) || !std::isfinite(patch_size_m)) {
    return Status::Error(ErrorKind::kConfig, "patch size must be a finite number > 0 (m)");
  }
  const double margin = patch_size_m / std::numbers::sqrt2;
  std::vector<double> cumulative(extents.size(), 0.0);
  double total = 0.0;
  for (std::size_t i = 0; i < extents.size(); ++i) {
    const double w = extents[i].max_x - extents[i].min_x - 2.0 * margin;
    const double d = extents[i].max_z - extents[i].min_z - 2.0 * margin;
    if (w > 0.0 && d > 0.0 && std::isfinite(w * d)) total += w * d;
    cumulative[i] = total;
  }
  if (count == 0) return Status::Ok();
  if (!(total > 0.0)) {
    return Status::Error(ErrorKind::kBadInput,
                         "no terrain source is large enough for patches of " +
                             std::to_string(patch_size_m) + " m (a source needs more than " +
                             std::to_string(2.0 * margin) + " m along x and z)");
  }
  TerrainRng rng(seed);
  out->reserve(static_cast<std::size_t>(count));
  for (int n = 0; n < count; ++n) {
    const double u = rng.Uniform() * total;
    std::size_t i = static_cast<std::size_t>(
        std::upper_bound(cumulative.begin(), cumulative.end(), u) - cumulative.begin());
    if (i >= extents.size()) i = extents.size() - 1;
    while (i > 0 && cumulative[i] == cumulative[i - 1]) --i;  // never a zero-area source
    const SourceExtent& e = extents[i];
    Placement p;
    p.source = static_cast<int>(i);
    p.x = e.min_x + margin + rng.Uniform() * (e.max_x - e.min_x - 2.0 * margin);
    p.z = e.min_z + margin + rng.Uniform() * (e.max_z - e.min_z - 2.0 * margin);
    p.yaw = rng.Uniform() * (2.0 * std::numbers::pi);
    out->push_back(p);
  }
  return Status::Ok();
}

void FootSamples::AllXz(std::vector<Eigen::Vector2d>* out) const {
  out->clear();
  out->reserve(size());
  out->insert(out->end(), contact_xz.begin(), contact_xz.end());
  out->insert(out->end(), free_xz.begin(), free_xz.end());
  out->insert(out->end(), airborne_xz.begin(), airborne_xz.end());
}

FootSamples FootSamples::Subset(int max_points) const {
  const std::size_t n = size();
  const std::size_t budget = static_cast<std::size_t>(std::max(max_points, 0));
  if (n <= budget) return *this;
  const std::size_t nc = contact_xz.size(), nf = free_xz.size(), na = airborne_xz.size();
  auto floor_of = [](std::size_t count) { return std::min<std::size_t>(count, 4); };
  // Contacts: 2/3 of the budget (all of it without other points); the rest in proportion.
  const std::size_t others = nf + na;
  std::size_t qc = others == 0 ? budget : std::max(floor_of(nc), budget * 2 / 3);
  qc = std::min(qc, nc);
  const std::size_t rest = budget > qc ? budget - qc : 0;
  std::size_t qf = others == 0 ? 0 : std::max(floor_of(nf), rest * nf / others);
  std::size_t qa = others == 0 ? 0 : std::max(floor_of(na), rest * na / others);
  qf = std::min(qf, nf);
  qa = std::min(qa, na);
  FootSamples s;
  TakeSubset(contact_xz, contact_y, contact_w, qc, &s.contact_xz, &s.contact_y, &s.contact_w);
  TakeSubset(free_xz, free_y, free_w, qf, &s.free_xz, &s.free_y, &s.free_w);
  TakeSubset(airborne_xz, airborne_limit_y, airborne_w, qa, &s.airborne_xz, &s.airborne_limit_y,
             &s.airborne_w);
  return s;
}

Status FootSamples::Check() const {
  if (contact_xz.size() != contact_y.size() || free_xz.size() != free_y.size() ||
      airborne_xz.size() != airborne_limit_y.size()) {
    return Status::Error(ErrorKind::kInternal, "foot samples: xz and y arrays differ in size");
  }
  auto weights_ok = [](const std::vector<double>& w, std::size_t n) {
    if (w.empty()) return true;
    if (w.size() != n) return false;
    for (double x : w) {
      if (!(x > 0.0) || !std::isfinite(x)) return false;
    }
    return true;
  };
  if (!weights_ok(contact_w, contact_xz.size()) || !weights_ok(free_w, free_xz.size()) ||
      !weights_ok(airborne_w, airborne_xz.size())) {
    return Status::Error(ErrorKind::kInternal,
                         "foot samples: weights must be empty or one finite weight > 0 a point");
  }
  if (!AllFinite(contact_xz) || !AllFinite(free_xz) || !AllFinite(airborne_xz) ||
      !AllFinite(contact_y) || !AllFinite(free_y) || !AllFinite(airborne_limit_y)) {
    return Status::Error(ErrorKind::kBadInput, "foot samples: a position is NaN or infinite");
  }
  return Status::Ok();
}

void FootSamplesFromJoints(std::span<const Eigen::Vector3d> positions,
                           std::span<const float> contacts, int frames, int begin, int end,
                           const std::array<double, 4>& sole_clearance_m,
                           std::span<const std::uint8_t> airborne_frames, int stride,
                           FootSamples* out) {
  *out = FootSamples();
  begin = std::max(begin, 0);
  end = std::min(end, frames);
  stride = std::max(stride, 1);
  auto down = [&](int f, int j) { return contacts[static_cast<std::size_t>(f) * 4 + j] >= 0.5f; };
  auto at = [&](int f, int j) -> const Eigen::Vector3d& {
    return positions[static_cast<std::size_t>(f) * 4 + j];
  };
  auto any_down = [&](int f) { return down(f, 0) || down(f, 1) || down(f, 2) || down(f, 3); };
  // Mean sole height of the joints down at frame f (f has at least one).
  auto down_height = [&](int f) {
    double sum = 0.0;
    int n = 0;
    for (int j = 0; j < 4; ++j) {
      if (down(f, j)) {
        sum += at(f, j).y() - sole_clearance_m[static_cast<std::size_t>(j)];
        ++n;
      }
    }
    return sum / n;
  };
  // The height of each contact run (a joint's consecutive frames down): its lowest sole.
  std::vector<double> planted_y(static_cast<std::size_t>(std::max(end - begin, 0)) * 4, 0.0);
  for (int j = 0; j < 4; ++j) {
    for (int f = begin; f < end;) {
      if (!down(f, j)) {
        ++f;
        continue;
      }
      int run_end = f;
      double lowest = std::numeric_limits<double>::infinity();
      for (; run_end < end && down(run_end, j); ++run_end) {
        lowest =
            std::min(lowest, at(run_end, j).y() - sole_clearance_m[static_cast<std::size_t>(j)]);
      }
      for (int g = f; g < run_end; ++g) {
        planted_y[static_cast<std::size_t>(g - begin) * 4 + static_cast<std::size_t>(j)] = lowest;
      }
      f = run_end;
    }
  }
  for (int f = begin; f < end; f += stride) {
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector3d& p = at(f, j);
      const double sole_y = p.y() - sole_clearance_m[static_cast<std::size_t>(j)];
      if (down(f, j)) {
        out->contact_xz.emplace_back(p.x(), p.z());
        out->contact_y.push_back(
            planted_y[static_cast<std::size_t>(f - begin) * 4 + static_cast<std::size_t>(j)]);
      } else {
        out->free_xz.emplace_back(p.x(), p.z());
        out->free_y.push_back(sole_y);
      }
    }
  }
  if (airborne_frames.empty()) return;
  // Flight runs: consecutive jump frames with no joint down.
  for (int f = begin; f < end;) {
    if (!(airborne_frames[static_cast<std::size_t>(f)] != 0 && !any_down(f))) {
      ++f;
      continue;
    }
    int run_end = f;
    while (run_end < end && airborne_frames[static_cast<std::size_t>(run_end)] != 0 &&
           !any_down(run_end)) {
      ++run_end;
    }
    int takeoff = f - 1;
    while (takeoff >= 0 && !any_down(takeoff)) --takeoff;
    int landing = run_end;
    while (landing < frames && !any_down(landing)) ++landing;
    double lowest = std::numeric_limits<double>::infinity();
    for (int g = f; g < run_end; ++g) {
      for (int j = 0; j < 4; ++j) {
        lowest = std::min(lowest, at(g, j).y() - sole_clearance_m[static_cast<std::size_t>(j)]);
      }
    }
    const bool has_takeoff = takeoff >= 0;
    const bool has_landing = landing < frames;
    const double h0 =
        has_takeoff ? down_height(takeoff) : (has_landing ? down_height(landing) : lowest);
    const double h1 = has_landing ? down_height(landing) : h0;
    const int f0 = has_takeoff ? takeoff : f - 1;
    const int f1 = has_landing ? landing : run_end;
    // Stay on the stride grid of the other samples.
    const int first = begin + (f - begin + stride - 1) / stride * stride;
    for (int g = first; g < run_end; g += stride) {
      const double t = f1 > f0 ? static_cast<double>(g - f0) / (f1 - f0) : 0.0;
      const double limit = h0 + t * (h1 - h0);
      for (int j = 0; j < 4; ++j) {
        const Eigen::Vector3d& p = at(g, j);
        out->airborne_xz.emplace_back(p.x(), p.z());
        out->airborne_limit_y.push_back(limit);
      }
    }
    f = run_end;
  }
}

Status FitOptions::Check() const {
  std::string problems;
  auto add = [&](const char* p) {
    if (!problems.empty()) problems += '\n';
    problems += p;
  };
  if (k < 1) add("k (variants) must be >= 1");
  if (prefilter_points < 0) add("prefilter_points must be >= 0 (0 = no prefilter)");
  if (!(prefilter_keep_fraction > 0.0 && prefilter_keep_fraction <= 1.0)) {
    add("prefilter_keep_fraction must be in (0, 1]");
  }
  if (coarse_points < 0) add("coarse_points must be >= 0 (0 = no coarse pass)");
  if (coarse_keep < k) add("coarse_keep must be >= k");
  if (!(free_weight >= 0.0) || !std::isfinite(free_weight)) add("free_weight must be >= 0");
  if (!(airborne_weight >= 0.0) || !std::isfinite(airborne_weight)) {
    add("airborne_weight must be >= 0");
  }
  if (!(flat_threshold_m >= 0.0) || !std::isfinite(flat_threshold_m)) {
    add("flat_threshold_m must be >= 0");
  }
  if (!(rbf.merge_distance_m > 0.0) || !std::isfinite(rbf.merge_distance_m)) {
    add("rbf.merge_distance_m must be > 0");
  }
  if (!(rbf.regularisation >= 0.0) || !std::isfinite(rbf.regularisation)) {
    add("rbf.regularisation must be >= 0");
  }
  if (rbf.max_centres < 1) add("rbf.max_centres must be >= 1");
  if (problems.empty()) return Status::Ok();
  return Status::Error(ErrorKind::kConfig, "terrain fit options: " + problems);
}

PlacementScore ScorePlacement(const FootSamples& feet, std::span<const double> heights,
                              const FitOptions& options) {
  return Score(feet, Totals(feet), heights.data(), options);
}

void ScorePlacements(const FootSamples& feet, std::span<const double> heights,
                     const FitOptions& options, std::span<double> scores) {
  const std::size_t n = feet.size();
  const ScoreTotals totals = Totals(feet);
  for (std::size_t p = 0; p < scores.size(); ++p) {
    scores[p] = Score(feet, totals, heights.data() + p * n, options).score;
  }
}

std::vector<int> TopK(std::span<const double> scores, int k) {
  std::vector<int> order;
  order.reserve(scores.size());
  for (std::size_t i = 0; i < scores.size(); ++i) {
    if (std::isfinite(scores[i])) order.push_back(static_cast<int>(i));
  }
  auto better = [&](int a, int b) {
    return scores[static_cast<std::size_t>(a)] < scores[static_cast<std::size_t>(b)] ||
           (scores[static_cast<std::size_t>(a)] == scores[static_cast<std::size_t>(b)] && a < b);
  };
  const std::size_t keep = std::min(order.size(), static_cast<std::size_t>(std::max(k, 0)));
  if (keep < order.size()) {
    std::nth_element(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(keep), order.end(),
                     better);
    order.resize(keep);
  }
  std::sort(order.begin(), order.end(), better);
  return order;
}

struct RbfInterpolator::Factorisation {
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
};

RbfInterpolator::RbfInterpolator() = default;
RbfInterpolator::~RbfInterpolator() = default;
RbfInterpolator::RbfInterpolator(RbfInterpolator&&) noexcept = default;
RbfInterpolator& RbfInterpolator::operator=(RbfInterpolator&&) noexcept = default;

Status RbfInterpolator::Prepare(std::span<const Eigen::Vector2d> xz, const RbfOptions& options) {
  centres_.clear();
  cluster_of_.assign(xz.size(), -1);
  cluster_size_.clear();
  lu_.reset();
  if (!AllFinite(xz)) return Status::Error(ErrorKind::kBadInput, "rbf: a position is not finite");
  if (!(options.merge_distance_m > 0.0)) {
    return Status::Error(ErrorKind::kConfig, "rbf: merge_distance_m must be > 0");
  }
  if (xz.empty()) return Status::Ok();
  // Greedy merge in input order on a grid of cell = distance: a point joins the first
  // cluster (lowest index) whose first point lies within the distance, else starts one.
  std::vector<Eigen::Vector2d> sums;
  for (double distance = options.merge_distance_m;; distance *= 2.0) {
    sums.clear();
    cluster_size_.clear();
    std::vector<Eigen::Vector2d> seeds;
    std::unordered_map<std::uint64_t, std::vector<int>> grid;
    auto key = [](std::int64_t gx, std::int64_t gz) {
      return (static_cast<std::uint64_t>(gx) << 32) ^ static_cast<std::uint64_t>(gz & 0xFFFFFFFF);
    };
    for (std::size_t i = 0; i < xz.size(); ++i) {
      const auto gx = static_cast<std::int64_t>(std::floor(xz[i].x() / distance));
      const auto gz = static_cast<std::int64_t>(std::floor(xz[i].y() / distance));
      int found = -1;
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          const auto it = grid.find(key(gx + dx, gz + dz));
          if (it == grid.end()) continue;
          for (int c : it->second) {
            if ((found < 0 || c < found) &&
                (seeds[static_cast<std::size_t>(c)] - xz[i]).norm() <= distance) {
              found = c;
            }
          }
        }
      }
      if (found < 0) {
        found = static_cast<int>(seeds.size());
        seeds.push_back(xz[i]);
        sums.push_back(Eigen::Vector2d::Zero());
        cluster_size_.push_back(0);
        grid[key(gx, gz)].push_back(found);
      }
      sums[static_cast<std::size_t>(found)] += xz[i];
      ++cluster_size_[static_cast<std::size_t>(found)];
      cluster_of_[i] = found;
    }
    if (static_cast<int>(seeds.size()) <= options.max_centres) break;
  }
  const std::size_t n = sums.size();
  centres_.resize(n);
  for (std::size_t c = 0; c < n; ++c) centres_[c] = sums[c] / cluster_size_[c];
  // [Phi + lambda I, 1; 1^T, 0], Phi_ij = |p_i - p_j|.
  const auto m = static_cast<Eigen::Index>(n);
  Eigen::MatrixXd a(m + 1, m + 1);
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      a(i, j) =
          (centres_[static_cast<std::size_t>(i)] - centres_[static_cast<std::size_t>(j)]).norm();
    }
    a(i, i) += options.regularisation;
    a(i, m) = 1.0;
    a(m, i) = 1.0;
  }
  a(m, m) = 0.0;
  lu_ = std::make_unique<Factorisation>();
  lu_->lu.compute(a);
  return Status::Ok();
}

Status RbfInterpolator::Fit(std::span<const double> residual_m, RbfCorrection* out) const {
  out->centres_.clear();
  out->weights_.clear();
  out->constant_ = 0.0;
  if (residual_m.size() != cluster_of_.size()) {
    return Status::Error(ErrorKind::kInternal, "rbf: one residual per prepared point");
  }
  if (!AllFinite(residual_m)) {
    return Status::Error(ErrorKind::kBadInput, "rbf: a residual is not finite");
  }
  if (centres_.empty()) return Status::Ok();
  const auto m = static_cast<Eigen::Index>(centres_.size());
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(m + 1);
  for (std::size_t i = 0; i < cluster_of_.size(); ++i) rhs(cluster_of_[i]) += residual_m[i];
  for (Eigen::Index c = 0; c < m; ++c) rhs(c) /= cluster_size_[static_cast<std::size_t>(c)];
  const Eigen::VectorXd solution = lu_->lu.solve(rhs);
  if (!solution.allFinite()) {
    return Status::Error(ErrorKind::kInternal, "rbf: the interpolation system is singular");
  }
  out->centres_ = centres_;
  out->weights_.assign(solution.data(), solution.data() + m);
  out->constant_ = solution(m);
  return Status::Ok();
}

Status RbfCorrection::Fit(std::span<const Eigen::Vector2d> xz, std::span<const double> residual_m,
                          const RbfOptions& options) {
  centres_.clear();
  weights_.clear();
  constant_ = 0.0;
  if (xz.size() != residual_m.size()) {
    return Status::Error(ErrorKind::kInternal, "rbf: positions and residuals differ in size");
  }
  RbfInterpolator interpolator;
  if (Status s = interpolator.Prepare(xz, options); !s.ok()) return s;
  return interpolator.Fit(residual_m, this);
}

double RbfCorrection::At(const Eigen::Vector2d& xz) const {
  double sum = constant_;
  for (std::size_t i = 0; i < centres_.size(); ++i) sum += weights_[i] * (xz - centres_[i]).norm();
  return sum;
}

void RbfCorrection::AddTo(std::span<const Eigen::Vector2d> xz, std::span<double> heights) const {
  if (centres_.empty() && constant_ == 0.0) return;
  for (std::size_t i = 0; i < xz.size(); ++i) heights[i] += At(xz[i]);
}

Status CorrectVariant(const FootSamples& feet, std::span<const double> heights,
                      const RbfInterpolator& rbf, TerrainVariant* variant) {
  if (heights.size() != feet.size()) {
    return Status::Error(ErrorKind::kInternal, "correct variant: one height per foot point");
  }
  const std::size_t nc = feet.contact_xz.size();
  std::vector<double> residual(nc);
  for (std::size_t i = 0; i < nc; ++i) {
    residual[i] = feet.contact_y[i] - (heights[i] + variant->offset_y);
  }
  if (Status s = rbf.Fit(residual, &variant->correction); !s.ok()) return s;
  return MeasureVariant(feet, heights, variant);
}

Status MeasureVariant(const FootSamples& feet, std::span<const double> heights,
                      TerrainVariant* variant) {
  if (heights.size() != feet.size()) {
    return Status::Error(ErrorKind::kInternal, "measure variant: one height per foot point");
  }
  if (!AllFinite(heights)) {
    return Status::Error(ErrorKind::kInternal,
                         "measure variant: a terrain height under the feet is missing");
  }
  const std::size_t nc = feet.contact_xz.size();
  const std::size_t nf = feet.free_xz.size();
  variant->max_contact_error_m = 0.0;
  for (std::size_t i = 0; i < nc; ++i) {
    const double h = heights[i] + variant->offset_y + variant->correction.At(feet.contact_xz[i]);
    variant->max_contact_error_m =
        std::max(variant->max_contact_error_m, std::fabs(h - feet.contact_y[i]));
  }
  variant->max_penetration_m = 0.0;
  variant->penetrating_points = 0;
  for (std::size_t i = 0; i < nf; ++i) {
    const double h = heights[nc + i] + variant->offset_y + variant->correction.At(feet.free_xz[i]);
    const double depth = h - feet.free_y[i];
    if (depth > 0.0) {
      ++variant->penetrating_points;
      variant->max_penetration_m = std::max(variant->max_penetration_m, depth);
    }
  }
  return Status::Ok();
}

}  // namespace mocapforge::terrain
