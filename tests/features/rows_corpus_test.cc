// Training rows (features/rows.h) of every clip of tests/data/corpus and of its mirror image,
// through the ingest and label stages (real contacts, gait and phase), on flat ground as the
// feature stage does before terrain fitting: mcst for every clip, pfnn for the 31-joint CMU
// clip. Invariants that hold for any motion: finite values, the row range, block shapes,
// sample 6 of T_i and sample 0 of T_{i+1} at the root facing (0, 1), unit directions, soft
// one-hot gaits, coarse vertices as the mean of their joints, X of row i+1 repeating Y of row
// i (pfnn and mcst with past frames in their own root), the pfnn rows as the mcst rows in
// PFNN's units, mirror images; and signs on real motion: walking goes forward (+z), the
// left-turn clip turns counter-clockwise (positive angular velocity about +y).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "features/layout.h"
#include "features/rows.h"
#include "formats/config.h"
#include "pipeline/clip_files.h"
#include "pipeline/inputs.h"
#include "pipeline/stages.h"
#include "tests/support/temp_dir.h"

namespace mocapforge::features {
namespace {
namespace fs = std::filesystem;

constexpr double kTol = 1e-5;

::testing::AssertionResult Near(double actual, double expected, double tol = kTol) {
  if (std::abs(actual - expected) <= tol * std::max(1.0, std::abs(expected))) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << actual << " vs expected " << expected;
}

using TempDir = ::mocapforge::testing::TempDir;  // tests/support/temp_dir.h

// One clip's canonical motion, labels and rows in both layouts.
struct ClipRows {
  std::string id;
  bool mirrored = false;
  pipeline::CanonicalClip clip;
  pipeline::ClipLabels labels;
  std::vector<int> joints;
  std::vector<double> heights;
  Layout mcst, pfnn;
  Rows mcst_rows, pfnn_rows;  // pfnn only for 31 joints
  bool has_pfnn = false;
};

RowOptions Options(formats::Layout layout) {
  RowOptions o;
  o.layout = layout;
  return o;
}

void Extract(ClipRows* c, const RowOptions& o, const Layout& layout, Rows* rows) {
  ClipSignals s;
  s.frames = c->clip.frames();
  s.fps = c->clip.fps;
  s.global = &c->clip.global;
  s.profile = &c->clip.profile;
  s.joints = c->joints;
  s.contacts = c->labels.contacts;
  s.gait = c->labels.gait;
  s.phase = c->labels.phase;
  s.dphase = c->labels.dphase;
  s.heights = c->heights;
  ExtractRows(s, layout, o, rows);
}

class CorpusRowsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir;
    const std::string corpus = fs::path(MOCAPFORGE_CORPUS_DIR).lexically_normal().string();
    const std::string config_path = tmp_->path() + "/config.toml";
    std::ofstream(config_path) << "[input]\nfiles = [\"" << corpus << "/cmu/*.bvh\", \"" << corpus
                               << "/bandai/*.bvh\"]\nmirror = true\n[output]\nwork = \"work\"\ndir = \"out\"\n";
    formats::Config config;
    const Status loaded = formats::LoadConfigFile(config_path, &config);
    ASSERT_TRUE(loaded.ok()) << loaded.message();
    pipeline::RunOptions options;
    options.quiet = true;
    options.threads = 2;
    pipeline::PipelineResult result;
    const Status run = pipeline::RunPipeline(config, options, pipeline::Stage::kLabel, {}, &result);
    ASSERT_TRUE(run.ok()) << run.message();
    clips_ = new std::vector<ClipRows>;
    for (const pipeline::IngestedClip& in : result.ingest.clips) {
      ASSERT_TRUE(in.ok) << in.id << ": " << in.reason;
      ClipRows c;
      c.id = in.id;
      c.mirrored = in.mirrored;
      Status s = pipeline::ReadClip(pipeline::ClipPath(config.output.work, in.id), &c.clip);
      ASSERT_TRUE(s.ok()) << s.message();
      s = pipeline::ReadLabels(pipeline::LabelsPath(config.output.work, in.id), &c.labels);
      ASSERT_TRUE(s.ok()) << s.message();
      c.joints = FeatureJoints(c.clip.skeleton, c.clip.profile);
      const double floor = FlatFloorHeight(c.clip.global, c.clip.skeleton, c.clip.profile);
      c.heights.assign(static_cast<std::size_t>(c.clip.frames()) * 3, floor);
      const int j = static_cast<int>(c.joints.size());
      c.mcst = MakeLayout(c.clip.profile, j, Options(formats::Layout::kMcst));
      Extract(&c, Options(formats::Layout::kMcst), c.mcst, &c.mcst_rows);
      c.has_pfnn = c.clip.skeleton.joint_count() == 31;
      if (c.has_pfnn) {
        c.pfnn = MakeLayout(c.clip.profile, j, Options(formats::Layout::kPfnn));
        Extract(&c, Options(formats::Layout::kPfnn), c.pfnn, &c.pfnn_rows);
      }
      clips_->push_back(std::move(c));
    }
  }
  static void TearDownTestSuite() {
    delete clips_;
    delete tmp_;
  }
  static const ClipRows* Find(const std::string& contains, bool mirrored) {
    for (const ClipRows& c : *clips_) {
      if (c.id.find(contains) != std::string::npos && c.mirrored == mirrored) return &c;
    }
    return nullptr;
  }
  static TempDir* tmp_;
  static std::vector<ClipRows>* clips_;
};
TempDir* CorpusRowsTest::tmp_ = nullptr;
std::vector<ClipRows>* CorpusRowsTest::clips_ = nullptr;

// Value (a, b[, c]) of a block in row r.
double At(const Rows& rows, const Block& b, bool is_x, int r, int a, int bb = -1, int c = -1) {
  int o = a;
  if (bb >= 0) o = o * b.shape[1] + bb;
  if (c >= 0) o = o * b.shape[2] + c;
  const std::size_t dim = static_cast<std::size_t>(is_x ? rows.x_dim : rows.y_dim);
  return (is_x ? rows.x : rows.y)[static_cast<std::size_t>(r) * dim + static_cast<std::size_t>(b.start + o)];
}

TEST_F(CorpusRowsTest, EveryClipAndMirrorHasRowsInBothLayouts) {
  ASSERT_EQ(clips_->size(), 10u);
  int pfnn = 0;
  for (const ClipRows& c : *clips_) {
    EXPECT_GT(c.mcst_rows.count, 0) << c.id;
    EXPECT_EQ(c.mcst.x_dim(), static_cast<int>(c.joints.size()) * 30 + static_cast<int>(c.clip.profile.groups.size()) * 30 + 144) << c.id;
    if (c.has_pfnn) {
      ++pfnn;
      EXPECT_GT(c.pfnn_rows.count, 0) << c.id;
      EXPECT_EQ(c.pfnn.x_dim(), 342);
      EXPECT_EQ(c.pfnn.y_dim(), 311);
      EXPECT_EQ(c.mcst.x_dim(), 930 + 360 + 144);
    } else {
      // Bandai: joint_Root (a static joint at the origin, above the hips) is not a feature joint.
      EXPECT_EQ(c.joints.size(), static_cast<std::size_t>(c.clip.skeleton.joint_count() - 1)) << c.id;
    }
  }
  EXPECT_EQ(pfnn, 2);  // 01_01 and its mirror
}

TEST_F(CorpusRowsTest, RowCountsShapesAndFiniteValues) {
  for (const ClipRows& c : *clips_) {
    for (const auto& [layout, rows] : {std::pair{&c.mcst, &c.mcst_rows}, std::pair{&c.pfnn, &c.pfnn_rows}}) {
      if (layout == &c.pfnn && !c.has_pfnn) continue;
      SCOPED_TRACE(c.id + " " + layout->name);
      int first = 0, last = 0;
      RowRange(c.clip.frames(), c.clip.fps, Options(layout->name == "pfnn" ? formats::Layout::kPfnn : formats::Layout::kMcst),
               &first, &last);
      ASSERT_EQ(rows->count, last - first + 1);
      ASSERT_EQ(rows->x.size(), static_cast<std::size_t>(rows->count) * static_cast<std::size_t>(layout->x_dim()));
      ASSERT_EQ(rows->y.size(), static_cast<std::size_t>(rows->count) * static_cast<std::size_t>(layout->y_dim()));
      EXPECT_EQ(rows->p.size(), layout->has_phase ? static_cast<std::size_t>(rows->count) : 0u);
      for (int r = 0; r < rows->count; ++r) EXPECT_EQ(rows->frame[static_cast<std::size_t>(r)], static_cast<std::uint32_t>(first + r));
      for (const std::vector<Block>* blocks : {&layout->x, &layout->y}) {
        int next = 0;
        for (const Block& b : *blocks) {
          EXPECT_EQ(b.start, next) << b.name;
          int size = 1;
          for (int d : b.shape) size *= d;
          EXPECT_EQ(size, b.size()) << b.name;
          next = b.stop;
        }
      }
      EXPECT_TRUE(std::all_of(rows->x.begin(), rows->x.end(), [](float v) { return std::isfinite(v); }));
      EXPECT_TRUE(std::all_of(rows->y.begin(), rows->y.end(), [](float v) { return std::isfinite(v); }));
      for (float p : rows->p) EXPECT_TRUE(p >= 0.0f && p < 1.0f) << p;
    }
  }
}

TEST_F(CorpusRowsTest, TrajectoriesAreInTheRootFrame) {
  for (const ClipRows& c : *clips_) {
    for (const auto& [layout, rows] : {std::pair{&c.mcst, &c.mcst_rows}, std::pair{&c.pfnn, &c.pfnn_rows}}) {
      if (layout == &c.pfnn && !c.has_pfnn) continue;
      SCOPED_TRACE(c.id + " " + layout->name);
      const bool pfnn = layout->name == "pfnn";
      const Block &tp = *layout->FindX("trajectory_positions"), &td = *layout->FindX("trajectory_directions"),
                  &th = *layout->FindX("trajectory_heights"), &tg = *layout->FindX("trajectory_gaits"),
                  &fp = *layout->FindY("future_positions"), &fd = *layout->FindY("future_directions"),
                  &ct = *layout->FindY("contacts");
      for (int r = 0; r < rows->count; ++r) {
        // Sample 6 of T_i is frame i: at the root, facing +z; so is sample 0 of T_{i+1}.
        EXPECT_TRUE(Near(At(*rows, tp, true, r, 0, 6), 0.0));
        EXPECT_TRUE(Near(At(*rows, tp, true, r, 1, 6), 0.0));
        EXPECT_TRUE(Near(At(*rows, td, true, r, 0, 6), 0.0));
        EXPECT_TRUE(Near(At(*rows, td, true, r, 1, 6), 1.0));
        EXPECT_TRUE(Near(At(*rows, fp, false, r, 0, 0), 0.0));
        EXPECT_TRUE(Near(At(*rows, fp, false, r, 1, 0), 0.0));
        EXPECT_TRUE(Near(At(*rows, fd, false, r, 0, 0), 0.0));
        EXPECT_TRUE(Near(At(*rows, fd, false, r, 1, 0), 1.0));
        for (int s = 0; s < kTrajectorySamples; ++s) {
          EXPECT_TRUE(Near(std::hypot(At(*rows, td, true, r, 0, s), At(*rows, td, true, r, 1, s)), 1.0));
          for (int w = 0; w < 3; ++w) EXPECT_TRUE(Near(At(*rows, th, true, r, w, s), 0.0));  // flat ground
          double sum = 0.0;
          for (int g = 0; g < tg.shape[0]; ++g) sum += At(*rows, tg, true, r, g, s);
          EXPECT_TRUE(Near(sum, 1.0, 1e-4));
        }
        for (int k = 0; k < 4; ++k) {
          const double v = At(*rows, ct, false, r, k);
          EXPECT_TRUE(v >= 0.0 && v <= 1.0);
        }
        // The hips sit on the root's vertical axis.
        if (pfnn) {
          EXPECT_TRUE(Near(At(*rows, *layout->FindX("joint_positions"), true, r, 0, 0), 0.0));
          EXPECT_TRUE(Near(At(*rows, *layout->FindY("joint_positions"), false, r, 0, 2), 0.0));
        } else {
          const Block& fine = *layout->FindX("fine_past");
          for (int k = 0; k < fine.shape[0]; ++k) {
            EXPECT_TRUE(Near(At(*rows, fine, true, r, k, 0, 0), 0.0));
            EXPECT_TRUE(Near(At(*rows, fine, true, r, k, 0, 2), 0.0));
          }
          EXPECT_TRUE(Near(At(*rows, *layout->FindY("pose"), false, r, 0, 0), 0.0));
          EXPECT_TRUE(Near(At(*rows, *layout->FindY("pose"), false, r, 0, 2), 0.0));
        }
      }
    }
  }
}

TEST_F(CorpusRowsTest, CoarseVerticesAreTheMeanOfTheirJoints) {
  for (const ClipRows& c : *clips_) {
    SCOPED_TRACE(c.id);
    std::map<int, int> column;  // joint id -> index among the feature joints
    for (std::size_t k = 0; k < c.joints.size(); ++k) column[c.joints[k]] = static_cast<int>(k);
    const Block &fine = *c.mcst.FindX("fine_past"), &coarse = *c.mcst.FindX("coarse_past");
    ASSERT_EQ(coarse.shape[1], static_cast<int>(c.clip.profile.groups.size()));
    for (int r = 0; r < c.mcst_rows.count; r += 7) {
      for (int k = 0; k < fine.shape[0]; ++k) {
        for (std::size_t g = 0; g < c.clip.profile.groups.size(); ++g) {
          const CoarseGroup& group = c.clip.profile.groups[g];
          for (int a = 0; a < 6; ++a) {
            double sum = 0.0;
            for (int j : group.joints) {
              ASSERT_TRUE(column.count(j)) << group.name << " holds joint " << j << ", not a feature joint";
              sum += At(c.mcst_rows, fine, true, r, k, column[j], a);
            }
            EXPECT_TRUE(Near(At(c.mcst_rows, coarse, true, r, k, static_cast<int>(g), a), sum / static_cast<double>(group.joints.size()), 1e-4))
                << group.name;
          }
        }
      }
    }
  }
}

// On flat ground, the input pose of row i+1 (frame i) is the output pose of row i: PFNN's
// X = (pose, velocity p[i+1] - p[i]) of frame i; mcst's fine past k = 1 (frame i, own root).
TEST_F(CorpusRowsTest, InputPoseOfTheNextRowIsThisRowsOutputPose) {
  for (const ClipRows& c : *clips_) {
    SCOPED_TRACE(c.id);
    const int j = static_cast<int>(c.joints.size());
    const Block &fine = *c.mcst.FindX("fine_past"), &pose = *c.mcst.FindY("pose");
    for (int r = 0; r + 1 < c.mcst_rows.count; ++r) {
      for (int q = 0; q < j; ++q) {
        for (int a = 0; a < 6; ++a) {
          ASSERT_TRUE(Near(At(c.mcst_rows, fine, true, r + 1, 0, q, a), At(c.mcst_rows, pose, false, r, q, a))) << r << " " << q << " " << a;
        }
      }
    }
    if (!c.has_pfnn) continue;
    const Block &xp = *c.pfnn.FindX("joint_positions"), &xv = *c.pfnn.FindX("joint_velocities"),
                &yp = *c.pfnn.FindY("joint_positions"), &yv = *c.pfnn.FindY("joint_velocities");
    for (int r = 0; r + 1 < c.pfnn_rows.count; ++r) {
      for (int q = 0; q < j; ++q) {
        for (int a = 0; a < 3; ++a) {
          ASSERT_TRUE(Near(At(c.pfnn_rows, xp, true, r + 1, q, a), At(c.pfnn_rows, yp, false, r, q, a)));
          ASSERT_TRUE(Near(At(c.pfnn_rows, xv, true, r + 1, q, a), At(c.pfnn_rows, yv, false, r, q, a)));
        }
      }
    }
  }
}

// The pfnn rows are the mcst rows in PFNN's units: cm (x 100), per frame (/ 60), PFNN's sign
// of the angular term; rotations equal (quaternion log in both).
TEST_F(CorpusRowsTest, PfnnRowsAreMcstRowsInPfnnUnits) {
  for (const ClipRows& c : *clips_) {
    if (!c.has_pfnn) continue;
    SCOPED_TRACE(c.id);
    ASSERT_EQ(c.pfnn_rows.frame[0], c.mcst_rows.frame[0]);
    const int n = std::min(c.pfnn_rows.count, c.mcst_rows.count);
    const double fps = c.clip.fps;
    const Layout &m = c.mcst, &p = c.pfnn;
    for (int r = 0; r < n; ++r) {
      for (const char* name : {"trajectory_positions", "trajectory_directions"}) {
        const double scale = std::string(name) == "trajectory_positions" ? 100.0 : 1.0;
        for (int a = 0; a < 2; ++a) {
          for (int s = 0; s < kTrajectorySamples; ++s) {
            ASSERT_TRUE(Near(At(c.pfnn_rows, *p.FindX(name), true, r, a, s), scale * At(c.mcst_rows, *m.FindX(name), true, r, a, s)));
          }
        }
      }
      const Block &mv = *m.FindY("root_velocity"), &pv = *p.FindY("root_velocity");
      EXPECT_TRUE(Near(At(c.pfnn_rows, pv, false, r, 0), At(c.mcst_rows, mv, false, r, 0) * 100.0 / fps));
      EXPECT_TRUE(Near(At(c.pfnn_rows, pv, false, r, 1), At(c.mcst_rows, mv, false, r, 1) * 100.0 / fps));
      EXPECT_TRUE(Near(At(c.pfnn_rows, pv, false, r, 2), -At(c.mcst_rows, mv, false, r, 2) / fps));
      const Block &pose = *m.FindY("pose"), &yp = *p.FindY("joint_positions"), &yr = *p.FindY("joint_rotations");
      for (int q = 0; q < static_cast<int>(c.joints.size()); ++q) {
        for (int a = 0; a < 3; ++a) {
          ASSERT_TRUE(Near(At(c.pfnn_rows, yp, false, r, q, a), 100.0 * At(c.mcst_rows, pose, false, r, q, a)));
          ASSERT_TRUE(Near(At(c.pfnn_rows, yr, false, r, q, a), At(c.mcst_rows, pose, false, r, q, 6 + a)));
        }
      }
    }
  }
}

// A mirrored clip's rows are the original's with x negated and left and right joints swapped
// (the label-derived columns are left out: contacts and gait are labelled on each clip).
TEST_F(CorpusRowsTest, MirroredClipsHaveMirroredRows) {
  int compared = 0;
  for (const ClipRows& m : *clips_) {
    if (!m.mirrored) continue;
    const ClipRows* o = nullptr;
    for (const ClipRows& c : *clips_) {
      if (!c.mirrored && pipeline::MirrorId(c.id) == m.id) o = &c;
    }
    ASSERT_NE(o, nullptr) << m.id;
    SCOPED_TRACE(m.id);
    ASSERT_EQ(o->mcst_rows.count, m.mcst_rows.count);
    std::vector<int> jm;
    for (int j : o->joints) {
      jm.push_back(static_cast<int>(std::find(o->joints.begin(), o->joints.end(), o->clip.profile.mirror[static_cast<std::size_t>(j)]) - o->joints.begin()));
    }
    const Layout& L = o->mcst;
    for (int r = 0; r < o->mcst_rows.count; ++r) {
      for (const char* name : {"trajectory_positions", "trajectory_directions"}) {
        for (int s = 0; s < kTrajectorySamples; ++s) {
          ASSERT_TRUE(Near(At(m.mcst_rows, *L.FindX(name), true, r, 0, s), -At(o->mcst_rows, *L.FindX(name), true, r, 0, s)));
          ASSERT_TRUE(Near(At(m.mcst_rows, *L.FindX(name), true, r, 1, s), At(o->mcst_rows, *L.FindX(name), true, r, 1, s)));
        }
      }
      const Block& rv = *L.FindY("root_velocity");
      ASSERT_TRUE(Near(At(m.mcst_rows, rv, false, r, 0), -At(o->mcst_rows, rv, false, r, 0)));
      ASSERT_TRUE(Near(At(m.mcst_rows, rv, false, r, 1), At(o->mcst_rows, rv, false, r, 1)));
      ASSERT_TRUE(Near(At(m.mcst_rows, rv, false, r, 2), -At(o->mcst_rows, rv, false, r, 2)));
      const Block& pose = *L.FindY("pose");
      const double sign[9] = {-1, 1, 1, -1, 1, 1, 1, -1, -1};
      for (std::size_t q = 0; q < o->joints.size(); ++q) {
        for (int a = 0; a < 9; ++a) {
          ASSERT_TRUE(Near(At(m.mcst_rows, pose, false, r, jm[q], a), sign[a] * At(o->mcst_rows, pose, false, r, static_cast<int>(q), a), 1e-4))
              << "row " << r << " joint " << q << " channel " << a;
        }
      }
    }
    ++compared;
  }
  EXPECT_EQ(compared, 5);
}

double MeanOf(const Rows& rows, const Block& b, int a) {
  double sum = 0.0;
  for (int r = 0; r < rows.count; ++r) sum += At(rows, b, false, r, a);
  return sum / rows.count;
}

// Signs on real motion: +z is forward, positive angular velocity is a left turn.
TEST_F(CorpusRowsTest, WalkingGoesForwardAndTheLeftTurnTurnsLeft) {
  const ClipRows* walk = Find("walk_normal", false);
  const ClipRows* run = Find("run_normal", false);
  const ClipRows* turn = Find("walk-turn-left", false);
  const ClipRows* wave = Find("wave-both-hands", false);
  ASSERT_TRUE(walk && run && turn && wave);
  const Block& rv = *walk->mcst.FindY("root_velocity");
  EXPECT_GT(MeanOf(walk->mcst_rows, rv, 1), 0.8);  // m/s forward
  EXPECT_LT(std::abs(MeanOf(walk->mcst_rows, rv, 0)), 0.2);
  EXPECT_GT(MeanOf(run->mcst_rows, rv, 1), 2.0);
  EXPECT_LT(std::abs(MeanOf(wave->mcst_rows, rv, 1)), 0.2);
  // Yaw turned over the rows of the left-turn clip (rad; counter-clockwise seen from above).
  const double turned = MeanOf(turn->mcst_rows, rv, 2) * turn->mcst_rows.count / turn->clip.fps;
  EXPECT_GT(turned, 0.5);
  const ClipRows* turn_mirror = Find("walk-turn-left", true);
  ASSERT_NE(turn_mirror, nullptr);
  EXPECT_LT(MeanOf(turn_mirror->mcst_rows, rv, 2), 0.0);
  RecordProperty("walk_speed_mps", std::to_string(MeanOf(walk->mcst_rows, rv, 1)));
  RecordProperty("left_turn_rad", std::to_string(turned));
}

}  // namespace
}  // namespace mocapforge::features
