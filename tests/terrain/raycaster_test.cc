// Tests of the Embree terrain ray caster (terrain/raycaster.h) and of the segment fitter on
// top of it (terrain/terrain_fitter.h): exact heights on analytic terrain (plane, slope, step,
// a mesh with an overhang), bilinear lookup vs ray cast, retries, placements, then fitting:
// the true patch ranks first among 2,000, the RBF correction puts every foot on the ground,
// penetrating free feet are reported, results do not depend on the thread count, and the
// coarse-to-fine top k matches the exhaustive top k on realistic walking segments.
#include "terrain/raycaster.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <numbers>
#include <string>
#include <thread>
#include <vector>

#include "features/contacts.h"
#include "terrain/terrain_fit.h"
#include "terrain/terrain_generate.h"
#include "formats/bvh.h"
#include "formats/heightmap.h"
#include "formats/obj_mesh.h"
#include "pipeline/raw_clip.h"
#include "terrain/terrain_fitter.h"
#include "tests/support/synthetic_walk.h"

namespace mocapforge::terrain {
namespace {

using terrain::FootSamples;
using terrain::Placement;
using formats::Heightmap;
using formats::TriangleMesh;
using pipeline::LoadRawClip;
using pipeline::RawClip;

Heightmap FromFunction(int width, int depth, double cell, double ox, double oz,
                       double (*f)(double, double)) {
  Heightmap h;
  h.width = width;
  h.depth = depth;
  h.cell_m = cell;
  h.origin_x = ox;
  h.origin_z = oz;
  for (int iz = 0; iz < depth; ++iz) {
    for (int ix = 0; ix < width; ++ix) {
      h.heights.push_back(static_cast<float>(f(ox + ix * cell, oz + iz * cell)));
    }
  }
  return h;
}

// The surface the ray caster triangulates: per cell, the triangles (ix, iz), (ix, iz+1),
// (ix+1, iz+1) where w >= u and (ix, iz), (ix+1, iz+1), (ix+1, iz) where u >= w.
double TriangulatedHeight(const Heightmap& h, double x, double z) {
  const double fx = (x - h.origin_x) / h.cell_m, fz = (z - h.origin_z) / h.cell_m;
  const int ix = std::min(static_cast<int>(fx), h.width - 2);
  const int iz = std::min(static_cast<int>(fz), h.depth - 2);
  const double u = fx - ix, w = fz - iz;
  const double h00 = h.Sample(ix, iz), h10 = h.Sample(ix + 1, iz);
  const double h01 = h.Sample(ix, iz + 1), h11 = h.Sample(ix + 1, iz + 1);
  return w >= u ? h00 + u * (h11 - h01) + w * (h01 - h00) : h00 + u * (h10 - h00) + w * (h11 - h10);
}

double Slope(double x, double z) { return 0.25 + 0.3 * x - 0.2 * z; }
double Flat(double, double) { return 1.5; }

std::vector<Eigen::Vector2d> RandomPoints(int n, double x0, double x1, double z0, double z1,
                                          std::uint64_t seed) {
  terrain::TerrainRng rng(seed);
  std::vector<Eigen::Vector2d> xz;
  for (int i = 0; i < n; ++i) xz.emplace_back(rng.Uniform(x0, x1), rng.Uniform(z0, z1));
  return xz;
}

// ---- analytic heightfields ---------------------------------------------------------------

TEST(Raycaster, PlaneAndSlopeHeightmapsGiveExactHeights) {
  TerrainRaycaster rc;
  ASSERT_TRUE(rc.AddHeightmap(FromFunction(11, 9, 0.5, 1.0, 2.0, Flat), "flat").ok());
  ASSERT_TRUE(rc.AddHeightmap(FromFunction(11, 9, 0.5, -2.0, 1.0, Slope), "slope").ok());
  ASSERT_TRUE(rc.Commit().ok());
  EXPECT_EQ(rc.source_count(), 2);
  EXPECT_EQ(rc.source(1).triangles, 2u * 10 * 8);
  EXPECT_DOUBLE_EQ(rc.source(1).extent.max_x, 3.0);
  EXPECT_DOUBLE_EQ(rc.source(1).extent.max_z, 5.0);

  const std::vector<Eigen::Vector2d> flat_xz = RandomPoints(1000, 1.0, 6.0, 2.0, 6.0, 1);
  std::vector<double> h(flat_xz.size());
  QueryStats stats;
  rc.Heights(0, flat_xz, h, &stats);
  for (double v : h) ASSERT_NEAR(v, 1.5, 1e-6);

  const std::vector<Eigen::Vector2d> xz = RandomPoints(1000, -2.0, 3.0, 1.0, 5.0, 2);
  rc.Heights(1, xz, h, &stats);
  for (std::size_t i = 0; i < xz.size(); ++i) {
    ASSERT_NEAR(h[i], Slope(xz[i].x(), xz[i].y()), 1e-6) << i;
  }
  // The corners of the source are inside it.
  const std::vector<Eigen::Vector2d> corners = {{-2.0, 1.0}, {3.0, 1.0}, {-2.0, 5.0}, {3.0, 5.0}};
  std::vector<double> hc(4);
  rc.Heights(1, corners, hc, &stats);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(hc[i], Slope(corners[i].x(), corners[i].y()), 1e-6);
  EXPECT_EQ(stats.rays, 2004);
  EXPECT_EQ(stats.misses, 0);
  EXPECT_GE(stats.retried, 1);  // the far corner is on no triangle's inside: retried
}

TEST(Raycaster, StepHeightmapIsLinearAcrossItsRampCell) {
  // 0 for x <= 0.4, 0.5 for x >= 0.5: the riser is the one cell [0.4, 0.5].
  Heightmap h =
      FromFunction(11, 4, 0.1, 0.0, 0.0, [](double x, double) { return x < 0.45 ? 0.0 : 0.5; });
  TerrainRaycaster rc;
  ASSERT_TRUE(rc.AddHeightmap(h).ok());
  ASSERT_TRUE(rc.Commit().ok());
  const std::vector<Eigen::Vector2d> xz = {{0.2, 0.15},  {0.7, 0.25}, {0.45, 0.1},
                                           {0.42, 0.27}, {0.4, 0.2},  {0.5, 0.05}};
  std::vector<double> out(xz.size());
  rc.Heights(0, xz, out, nullptr);
  EXPECT_NEAR(out[0], 0.0, 1e-6);
  EXPECT_NEAR(out[1], 0.5, 1e-6);
  EXPECT_NEAR(out[2], 0.25, 1e-6);
  EXPECT_NEAR(out[3], 0.1, 1e-6);
  EXPECT_NEAR(out[4], 0.0, 1e-6);
  EXPECT_NEAR(out[5], 0.5, 1e-6);
}

// Two quads (a, b, c, d counter-clockwise seen from above) as 4 triangles.
void AddQuad(TriangleMesh* m, std::initializer_list<std::array<float, 3>> corners) {
  const auto base = static_cast<std::uint32_t>(m->vertex_count());
  for (const auto& c : corners) m->xyz.insert(m->xyz.end(), c.begin(), c.end());
  m->indices.insert(m->indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

TEST(Raycaster, MeshStepAndOverhangReportTheTopSurface) {
  TriangleMesh m;
  // Ground at 0 over [0, 4] x [0, 4], a vertical step to 0.3 at x = 4 over [4, 6] x [0, 4].
  AddQuad(&m, {{{0, 0, 0}}, {{0, 0, 4}}, {{4, 0, 4}}, {{4, 0, 0}}});
  AddQuad(&m, {{{4, 0, 0}}, {{4, 0, 4}}, {{4, 0.3f, 4}}, {{4, 0.3f, 0}}});  // riser (vertical)
  AddQuad(&m, {{{4, 0.3f, 0}}, {{4, 0.3f, 4}}, {{6, 0.3f, 4}}, {{6, 0.3f, 0}}});
  // A slab floating over [1, 2] x [1, 2]: top at 2, underside at 1.5 (an overhang).
  AddQuad(&m, {{{1, 2, 1}}, {{1, 2, 2}}, {{2, 2, 2}}, {{2, 2, 1}}});
  AddQuad(&m, {{{1, 1.5f, 1}}, {{2, 1.5f, 1}}, {{2, 1.5f, 2}}, {{1, 1.5f, 2}}});
  TerrainRaycaster rc;
  ASSERT_TRUE(rc.AddMesh(m, "steps.obj").ok());
  ASSERT_TRUE(rc.Commit().ok());
  EXPECT_EQ(rc.source(0).kind, SourceKind::kMesh);
  EXPECT_DOUBLE_EQ(rc.source(0).max_y, 2.0);
  const std::vector<Eigen::Vector2d> xz = {{0.5, 0.5}, {3.9, 2.0},   {4.1, 2.0}, {5.5, 3.5},
                                           {1.5, 1.5}, {1.01, 1.99}, {2.5, 1.5}};
  std::vector<double> out(xz.size());
  QueryStats stats;
  rc.Heights(0, xz, out, &stats);
  EXPECT_NEAR(out[0], 0.0, 1e-6);
  EXPECT_NEAR(out[1], 0.0, 1e-6);
  EXPECT_NEAR(out[2], 0.3, 1e-6);
  EXPECT_NEAR(out[3], 0.3, 1e-6);
  EXPECT_NEAR(out[4], 2.0, 1e-6);  // top of the overhang, not the ground under it
  EXPECT_NEAR(out[5], 2.0, 1e-6);
  EXPECT_NEAR(out[6], 0.0, 1e-6);
  EXPECT_EQ(stats.misses, 0);

  // Ceilings: upward rays from under the slab hit its underside; elsewhere open sky.
  const std::vector<Eigen::Vector3d> from = {{1.5, 0.1, 1.5}, {3.0, 0.1, 3.0}, {1.5, 1.7, 1.5}};
  std::vector<double> up(from.size());
  rc.UpwardHits(0, from, up, nullptr);
  EXPECT_NEAR(up[0], 1.5, 1e-6);
  EXPECT_EQ(up[1], std::numeric_limits<double>::infinity());
  EXPECT_NEAR(up[2], 2.0, 1e-6);  // inside the slab: its top seen from below
}

TEST(Raycaster, RejectsNaNAndDegenerateTriangles) {
  TriangleMesh m;
  AddQuad(&m, {{{0, 0, 0}}, {{0, 0, 1}}, {{1, 0, 1}}, {{1, 0, 0}}});
  TriangleMesh nan = m;
  nan.xyz[4] = std::numeric_limits<float>::quiet_NaN();
  TerrainRaycaster rc;
  const Status s = rc.AddMesh(nan, "nan.obj");
  EXPECT_EQ(s.kind(), ErrorKind::kBadInput);
  EXPECT_EQ(s.message(), "nan.obj: vertex 1 is not finite (NaN or Inf), used by triangle 0");
  TriangleMesh flat = m;
  flat.xyz[6 + 2] = 0.0f;  // vertex 2 onto the line of vertices 0 and 3
  flat.xyz[6 + 0] = 0.5f;
  EXPECT_NE(rc.AddMesh(flat, "flat.obj").message().find("is degenerate"), std::string::npos);
  EXPECT_EQ(rc.source_count(), 0);
  Heightmap bad = FromFunction(3, 3, 1.0, 0, 0, Flat);
  bad.heights[4] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(rc.AddHeightmap(bad, "bad.txt").message(),
            "bad.txt: height at row 2, column 2 is not finite");
}

// ---- bilinear lookup vs ray cast ---------------------------------------------------------

TEST(Raycaster, EmbreeSurfaceIsTheDocumentedTriangulation) {
  // The heights are re-evaluated on the grid in double, so this checks the surface Embree
  // itself intersects: a source without a coarse level answers Detail::kCoarse from its full
  // scene with the float ray distance. On a rough map the two diagonals of a cell differ by up
  // to half a metre, so a grid built with the other split fails by far more than float error.
  Heightmap h;
  h.width = 33;
  h.depth = 29;
  h.cell_m = 0.1;
  h.origin_x = 2.0;
  h.origin_z = -5.0;
  terrain::TerrainRng rng(19);
  for (int i = 0; i < h.width * h.depth; ++i) {
    h.heights.push_back(static_cast<float>(rng.Uniform(-0.5, 0.5)));
  }
  RaycasterOptions options;
  options.coarse_cell_m = 0.0;  // no coarse level: kCoarse queries the full scene
  TerrainRaycaster rc(options);
  ASSERT_TRUE(rc.AddHeightmap(h).ok());
  ASSERT_TRUE(rc.Commit().ok());
  ASSERT_EQ(rc.source(0).coarse_factor, 1);
  std::vector<Eigen::Vector2d> xz;
  for (int i = 0; i < 4000; ++i) {
    xz.emplace_back(rng.Uniform(h.origin_x, h.max_x()), rng.Uniform(h.origin_z, h.max_z()));
  }
  std::vector<double> exact(xz.size()), ray(xz.size());
  rc.Heights(0, xz, exact, nullptr, Detail::kFull);
  rc.Heights(0, xz, ray, nullptr, Detail::kCoarse);
  double worst_other_diagonal = 0.0;
  for (std::size_t i = 0; i < xz.size(); ++i) {
    ASSERT_NEAR(exact[i], TriangulatedHeight(h, xz[i].x(), xz[i].y()), 1e-9) << i;
    ASSERT_NEAR(ray[i], exact[i], 1e-5) << i;  // float ray distance from ~1.5 m above
    // The other split, (ix+1, iz)-(ix, iz+1), as a measure of what the check can see.
    const double fx = (xz[i].x() - h.origin_x) / h.cell_m, fz = (xz[i].y() - h.origin_z) / h.cell_m;
    const int ix = std::min(static_cast<int>(fx), h.width - 2);
    const int iz = std::min(static_cast<int>(fz), h.depth - 2);
    const double u = fx - ix, w = fz - iz;
    const double h00 = h.Sample(ix, iz), h10 = h.Sample(ix + 1, iz);
    const double h01 = h.Sample(ix, iz + 1), h11 = h.Sample(ix + 1, iz + 1);
    const double other = u + w <= 1.0 ? h00 + u * (h10 - h00) + w * (h01 - h00)
                                       : h11 + (1.0 - u) * (h01 - h11) + (1.0 - w) * (h10 - h11);
    worst_other_diagonal = std::max(worst_other_diagonal, std::fabs(other - exact[i]));
  }
  EXPECT_GT(worst_other_diagonal, 0.1);
}

TEST(Raycaster, AgreesWithBilinearAtVerticesEdgesAndCentres) {
  // A random heightmap: the triangulation (diagonal (ix, iz)-(ix+1, iz+1)) and the bilinear
  // patch agree at the vertices and along every cell edge; at a cell centre they differ by
  // exactly (h10 + h01 - h00 - h11) / 4.
  Heightmap h;
  h.width = 17;
  h.depth = 13;
  h.cell_m = 0.25;
  h.origin_x = -1.0;
  h.origin_z = 3.0;
  terrain::TerrainRng rng(7);
  for (int i = 0; i < h.width * h.depth; ++i) {
    h.heights.push_back(static_cast<float>(rng.Uniform(-0.5, 0.5)));
  }
  TerrainRaycaster rc;
  ASSERT_TRUE(rc.AddHeightmap(h).ok());
  ASSERT_TRUE(rc.Commit().ok());
  std::vector<Eigen::Vector2d> vertices, edges, centres;
  std::vector<double> centre_gap;
  for (int iz = 0; iz < h.depth; ++iz) {
    for (int ix = 0; ix < h.width; ++ix) {
      const double x = h.origin_x + ix * h.cell_m, z = h.origin_z + iz * h.cell_m;
      vertices.emplace_back(x, z);
      if (ix + 1 < h.width) edges.emplace_back(x + 0.3 * h.cell_m, z);
      if (iz + 1 < h.depth) edges.emplace_back(x, z + 0.7 * h.cell_m);
      if (ix + 1 < h.width && iz + 1 < h.depth) {
        centres.emplace_back(x + 0.5 * h.cell_m, z + 0.5 * h.cell_m);
        const double h00 = h.Sample(ix, iz), h10 = h.Sample(ix + 1, iz);
        const double h01 = h.Sample(ix, iz + 1), h11 = h.Sample(ix + 1, iz + 1);
        centre_gap.push_back((h10 + h01 - h00 - h11) / 4.0);
      }
    }
  }
  for (const auto* set : {&vertices, &edges}) {
    std::vector<double> ray(set->size());
    rc.Heights(0, *set, ray, nullptr);
    for (std::size_t i = 0; i < set->size(); ++i) {
      ASSERT_NEAR(ray[i], h.At((*set)[i].x(), (*set)[i].y()), 1e-6) << i;
    }
  }
  std::vector<double> ray(centres.size());
  rc.Heights(0, centres, ray, nullptr);
  for (std::size_t i = 0; i < centres.size(); ++i) {
    ASSERT_NEAR(h.At(centres[i].x(), centres[i].y()) - ray[i], centre_gap[i], 1e-6) << i;
  }

  // A separable map f(x) + g(z) has planar cells: both agree everywhere.
  Heightmap sep = FromFunction(17, 13, 0.25, 0.0, 0.0, [](double x, double z) {
    return 0.3 * std::sin(3.0 * x) + 0.2 * z * z;
  });
  TerrainRaycaster rc2;
  ASSERT_TRUE(rc2.AddHeightmap(sep).ok());
  ASSERT_TRUE(rc2.Commit().ok());
  const std::vector<Eigen::Vector2d> xz = RandomPoints(2000, 0.0, 4.0, 0.0, 3.0, 3);
  std::vector<double> out(xz.size());
  rc2.Heights(0, xz, out, nullptr);
  for (std::size_t i = 0; i < xz.size(); ++i) {
    ASSERT_NEAR(out[i], sep.At(xz[i].x(), xz[i].y()), 1e-6) << i;
  }
}

// ---- batching, retries, placements, threads ----------------------------------------------

TEST(Raycaster, EveryBatchModeGivesTheSameHeights) {
  const Heightmap map = terrain::GenerateTerrain(terrain::TerrainKind::kRocks, 3, 128, 0.05);
  const std::vector<Eigen::Vector2d> xz = RandomPoints(5000, 0.0, 6.4, 0.0, 6.4, 4);
  std::vector<double> reference;
  for (RayBatchMode mode :
       {RayBatchMode::kPacket16, RayBatchMode::kStream, RayBatchMode::kSingle}) {
    for (bool sort : {true, false}) {
      RaycasterOptions options;
      options.mode = mode;
      options.sort_rays = sort;
      TerrainRaycaster rc(options);
      ASSERT_TRUE(rc.AddHeightmap(map).ok());
      ASSERT_TRUE(rc.Commit().ok());
      std::vector<double> out(xz.size());
      QueryStats stats;
      rc.Heights(0, xz, out, &stats);
      EXPECT_EQ(stats.misses, 0);
      if (reference.empty()) {
        reference = out;
        for (std::size_t i = 0; i < xz.size(); ++i) {
          ASSERT_NEAR(out[i], TriangulatedHeight(map, xz[i].x(), xz[i].y()), 1e-6) << i;
        }
      }
      for (std::size_t i = 0; i < xz.size(); ++i) {
        ASSERT_NEAR(out[i], reference[i], 1e-12) << static_cast<int>(mode) << sort << i;
      }
    }
  }
}

TEST(Raycaster, CoarseLevelOfDetailApproximatesTheFullScene) {
  // 0.025 m cells: a coarse level of detail every 4th sample (coarse_cell_m = 0.1 m). On a
  // plane it is exact (up to the float ray distance); on bumpy terrain it is close.
  TerrainRaycaster rc;
  ASSERT_TRUE(rc.AddHeightmap(FromFunction(201, 161, 0.025, -2.0, 1.0, Slope)).ok());
  const Heightmap rocks = terrain::GenerateTerrain(terrain::TerrainKind::kRocks, 5, 256, 0.025);
  ASSERT_TRUE(rc.AddHeightmap(rocks).ok());
  TriangleMesh m;
  AddQuad(&m, {{{0, 0, 0}}, {{0, 0, 4}}, {{4, 0, 4}}, {{4, 0, 0}}});
  ASSERT_TRUE(rc.AddMesh(m).ok());
  ASSERT_TRUE(rc.Commit().ok());
  EXPECT_EQ(rc.source(0).coarse_factor, 4);
  EXPECT_EQ(rc.source(2).coarse_factor, 1);  // meshes have none: kCoarse uses the mesh
  const std::vector<Eigen::Vector2d> xz = RandomPoints(3000, -2.0, 3.0, 1.0, 5.0, 11);
  std::vector<double> coarse(xz.size()), full(xz.size());
  QueryStats stats;
  rc.Heights(0, xz, coarse, &stats, Detail::kCoarse);
  for (std::size_t i = 0; i < xz.size(); ++i) {
    ASSERT_NEAR(coarse[i], Slope(xz[i].x(), xz[i].y()), 1e-5) << i;
  }
  EXPECT_EQ(stats.misses, 0);
  const std::vector<Eigen::Vector2d> rxz = RandomPoints(3000, 0.0, 6.4, 0.0, 6.4, 12);
  rc.Heights(1, rxz, coarse, nullptr, Detail::kCoarse);
  rc.Heights(1, rxz, full, nullptr, Detail::kFull);
  double mean_abs = 0.0;
  for (std::size_t i = 0; i < rxz.size(); ++i) mean_abs += std::fabs(coarse[i] - full[i]);
  EXPECT_LT(mean_abs / static_cast<double>(rxz.size()), 0.01);
  std::vector<double> on_mesh(1);
  rc.Heights(2, std::vector<Eigen::Vector2d>{{1.0, 1.0}}, on_mesh, nullptr, Detail::kCoarse);
  EXPECT_NEAR(on_mesh[0], 0.0, 1e-6);
}

TEST(Raycaster, MissesAreRetriedWithATinyOffsetAndCounted) {
  TerrainRaycaster rc;
  ASSERT_TRUE(rc.AddHeightmap(FromFunction(11, 9, 0.5, -2.0, 1.0, Slope)).ok());
  ASSERT_TRUE(rc.Commit().ok());
  // 5e-5 m outside the +x edge: the (+1e-4, +1e-4) offset still misses, (-1e-4, +1e-4) hits;
  // the height is the edge triangle's plane at the original point. 1 m outside: the 4 retries
  // miss.
  const std::vector<Eigen::Vector2d> xz = {{3.0 + 5e-5, 2.2}, {4.0, 2.2}, {1.0, 2.0}};
  std::vector<double> out(xz.size());
  QueryStats stats;
  rc.Heights(0, xz, out, &stats);
  EXPECT_NEAR(out[0], Slope(3.0 + 5e-5, 2.2), 1e-6);
  EXPECT_TRUE(std::isnan(out[1]));
  EXPECT_NEAR(out[2], Slope(1.0, 2.0), 1e-6);
  EXPECT_EQ(stats.rays, 3);
  EXPECT_EQ(stats.retried, 2);
  EXPECT_EQ(stats.retry_casts, 2 + 4);
  EXPECT_EQ(stats.misses, 1);
}

TEST(Raycaster, PlacementsTransformPatchFrameIntoSourceFrame) {
  const Placement p{0, 1.0, 2.0, std::numbers::pi / 2};
  const std::vector<Eigen::Vector2d> patch = {{1.0, 0.0}, {0.0, 1.0}, {0.5, -0.25}};
  std::vector<Eigen::Vector2d> source(patch.size());
  terrain::SourceFromPatch(p, patch, source);
  EXPECT_NEAR(source[0].x(), 1.0, 1e-12);  // +x of the patch is -z of the source at yaw 90 deg
  EXPECT_NEAR(source[0].y(), 1.0, 1e-12);
  EXPECT_NEAR(source[1].x(), 2.0, 1e-12);
  EXPECT_NEAR(source[1].y(), 2.0, 1e-12);

  TerrainRaycaster rc;
  ASSERT_TRUE(rc.AddHeightmap(FromFunction(11, 9, 0.5, -2.0, 1.0, Slope)).ok());
  ASSERT_TRUE(rc.Commit().ok());
  std::vector<double> under(patch.size()), direct(patch.size());
  rc.HeightsUnderPlacement(p, patch, under, nullptr);
  rc.Heights(0, source, direct, nullptr);
  EXPECT_EQ(under, direct);
  // Many placements at once: [placements][points], the same as one at a time.
  const std::vector<Placement> many = {p, {0, 0.0, 3.0, 1.0}, {0, 0.5, 2.5, -2.0}};
  std::vector<double> batch(many.size() * patch.size());
  rc.HeightsUnderPlacements(many, patch, batch, nullptr);
  for (std::size_t k = 0; k < many.size(); ++k) {
    rc.HeightsUnderPlacement(many[k], patch, under, nullptr);
    for (std::size_t i = 0; i < patch.size(); ++i) EXPECT_EQ(batch[k * patch.size() + i], under[i]);
  }
}

TEST(Raycaster, ConcurrentQueriesAgree) {
  const Heightmap map = terrain::GenerateTerrain(terrain::TerrainKind::kHills, 9, 256, 0.1);
  TerrainRaycaster rc;
  ASSERT_TRUE(rc.AddHeightmap(map).ok());
  ASSERT_TRUE(rc.Commit().ok());
  const std::vector<Eigen::Vector2d> xz = RandomPoints(20000, 0.0, 25.6, 0.0, 25.6, 5);
  std::vector<double> serial(xz.size());
  rc.Heights(0, xz, serial, nullptr);
  std::vector<std::vector<double>> results(4, std::vector<double>(xz.size()));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back(
        [&, t] { rc.Heights(0, xz, results[static_cast<std::size_t>(t)], nullptr); });
  }
  for (std::thread& t : threads) t.join();
  for (const std::vector<double>& r : results) EXPECT_EQ(r, serial);
}

// ---- fitting -----------------------------------------------------------------------------

// Synthetic walks: tests/support/synthetic_walk.h.
using mocapforge::testing::GroundUnder;
using mocapforge::testing::MakeSyntheticWalk;
using mocapforge::testing::SyntheticWalk;
using mocapforge::testing::WalkOn;

class Fitting : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    maps_ = new std::vector<Heightmap>(terrain::GenerateTerrainSet(11, 6, 256, 0.1));
    rc_ = new TerrainRaycaster();
    for (const Heightmap& m : *maps_) ASSERT_TRUE(rc_->AddHeightmap(m).ok());
    ASSERT_TRUE(rc_->Commit().ok());
    placements_ = new std::vector<Placement>();
    ASSERT_TRUE(terrain::SamplePatches(rc_->Extents(), 2000, 5.0, 5, placements_).ok());
  }
  static void TearDownTestSuite() {
    delete placements_;
    delete rc_;
    delete maps_;
  }
  // The first placement at or after `from` on a source of the given kind.
  static int PlacementOn(terrain::TerrainKind kind, int from) {
    for (int i = from; i < static_cast<int>(placements_->size()); ++i) {
      if ((*placements_)[static_cast<std::size_t>(i)].source % terrain::kTerrainKindCount ==
          static_cast<int>(kind)) {
        return i;
      }
    }
    return -1;
  }
  static std::vector<Heightmap>* maps_;
  static TerrainRaycaster* rc_;
  static std::vector<Placement>* placements_;
};
std::vector<Heightmap>* Fitting::maps_ = nullptr;
TerrainRaycaster* Fitting::rc_ = nullptr;
std::vector<Placement>* Fitting::placements_ = nullptr;

TEST_F(Fitting, SamplePatchesIsDeterministicAndInside) {
  std::vector<Placement> again, other;
  ASSERT_TRUE(terrain::SamplePatches(rc_->Extents(), 2000, 5.0, 5, &again).ok());
  ASSERT_TRUE(terrain::SamplePatches(rc_->Extents(), 2000, 5.0, 6, &other).ok());
  EXPECT_EQ(again, *placements_);
  EXPECT_NE(other, *placements_);
  const double margin = 5.0 / std::numbers::sqrt2;
  std::vector<int> per_source(6, 0);
  for (const Placement& p : *placements_) {
    ASSERT_GE(p.x, margin);
    ASSERT_LE(p.x, 25.6 - margin);
    ASSERT_GE(p.z, margin);
    ASSERT_LE(p.z, 25.6 - margin);
    ASSERT_GE(p.yaw, 0.0);
    ASSERT_LT(p.yaw, 2 * std::numbers::pi);
    ++per_source[static_cast<std::size_t>(p.source)];
  }
  for (int n : per_source) EXPECT_GT(n, 250);  // equal areas: about 333 each
  std::vector<Placement> none;
  const std::vector<terrain::SourceExtent> tiny = {{0, 0, 3, 3}};
  EXPECT_FALSE(terrain::SamplePatches(tiny, 10, 5.0, 1, &none).ok());
}

TEST_F(Fitting, TheTruePatchRanksFirstAmong2000) {
  const int truth = PlacementOn(terrain::TerrainKind::kHills, 1000);
  ASSERT_GE(truth, 0);
  const SyntheticWalk walk = MakeSyntheticWalk(21, {3.0, -2.0}, 4.0, 2);
  std::vector<double> ground =
      GroundUnder(*rc_, (*placements_)[static_cast<std::size_t>(truth)], walk);
  for (double& g : ground) g += 0.3;  // the capture floor is 0.3 m above the patch's heights
  FootSamples feet = WalkOn(walk, ground, 0.0, 1);
  ASSERT_GT(feet.size(), 400u);
  // One free foot (the 11th) 5 cm under the ground: reported as penetrating.
  std::size_t point = 0;
  for (std::size_t free_index = 0; point < walk.xz.size(); ++point) {
    if (!walk.down[point] && free_index++ == 10) break;
  }
  feet.free_y[10] = ground[point] - 0.05;
  FitResult result;

  ASSERT_TRUE(FitSegment(*rc_, *placements_, feet, terrain::FitOptions(), &result).ok());
  ASSERT_FALSE(result.flat);
  ASSERT_EQ(result.variants.size(), 10u);
  const terrain::TerrainVariant& best = result.variants[0];
  EXPECT_EQ(best.placement_index, truth);
  EXPECT_NEAR(best.offset_y, 0.3, 1e-6);
  EXPECT_LT(best.score.contact_mse, 1e-12);
  EXPECT_EQ(best.penetrating_points, 1);
  EXPECT_NEAR(best.max_penetration_m, 0.05, 1e-6);
  EXPECT_LT(best.max_contact_error_m, 1e-6);
  for (std::size_t v = 1; v < result.variants.size(); ++v) {
    EXPECT_GE(result.variants[v].score.score, result.variants[v - 1].score.score);
  }
  EXPECT_EQ(result.candidates, 2000);
  EXPECT_EQ(result.prefiltered, 300);  // prefilter_keep_fraction 0.15 of 2000
  EXPECT_EQ(result.rescored, 192);     // coarse_keep
  EXPECT_EQ(result.rays.misses, 0);
}

TEST_F(Fitting, CorrectionPutsEveryFootOnTheGround) {
  // Walk on one patch with 3 mm of per-step noise; fit against all: every variant, corrected,
  // passes within 1 mm of every foot-down point.
  const int truth = PlacementOn(terrain::TerrainKind::kRocks, 300);
  const SyntheticWalk walk = MakeSyntheticWalk(22, {-1.0, 4.0}, 4.0, 2);
  const std::vector<double> ground =
      GroundUnder(*rc_, (*placements_)[static_cast<std::size_t>(truth)], walk);
  const FootSamples feet = WalkOn(walk, ground, 0.003, 2);
  FitResult result;
  ASSERT_TRUE(FitSegment(*rc_, *placements_, feet, terrain::FitOptions(), &result).ok());
  ASSERT_EQ(result.variants.size(), 10u);
  double worst = 0.0, worst_before = 0.0;
  for (const terrain::TerrainVariant& v : result.variants) {
    std::vector<double> h(feet.contact_xz.size());
    VariantHeights(*rc_, v, feet.contact_xz, h, nullptr);
    terrain::TerrainVariant uncorrected = v;
    uncorrected.correction = terrain::RbfCorrection();
    std::vector<double> h0(feet.contact_xz.size());
    VariantHeights(*rc_, uncorrected, feet.contact_xz, h0, nullptr);
    for (std::size_t i = 0; i < h.size(); ++i) {
      worst = std::max(worst, std::fabs(h[i] - feet.contact_y[i]));
      worst_before = std::max(worst_before, std::fabs(h0[i] - feet.contact_y[i]));
    }
    EXPECT_LT(v.max_contact_error_m, 1e-3);
  }
  std::cout << "max contact error before correction " << worst_before * 1000 << " mm, after "
            << worst * 1000 << " mm\n";
  EXPECT_GT(worst_before, 1e-3);
  EXPECT_LT(worst, 1e-3);
}

TEST_F(Fitting, FlatSegmentsGetOnePlane) {
  const SyntheticWalk walk = MakeSyntheticWalk(23, {0.0, 0.0}, 3.0, 2);
  std::vector<double> ground(walk.xz.size());
  for (std::size_t i = 0; i < ground.size(); ++i) ground[i] = 0.8 + 0.003 * walk.xz[i].x();
  const FootSamples feet = WalkOn(walk, ground, 0.002, 3);
  FitResult result;
  ASSERT_TRUE(FitSegment(*rc_, *placements_, feet, terrain::FitOptions(), &result).ok());
  EXPECT_TRUE(result.flat);
  ASSERT_EQ(result.variants.size(), 1u);
  double mean = 0.0;
  for (double y : feet.contact_y) mean += y;
  mean /= static_cast<double>(feet.contact_y.size());
  EXPECT_EQ(result.variants[0].placement.source, terrain::kFlatSource);
  EXPECT_DOUBLE_EQ(result.variants[0].offset_y, mean);
  std::vector<double> h(2);
  const std::vector<Eigen::Vector2d> xz = {{100.0, 100.0}, {-3.0, 7.0}};
  VariantHeights(*rc_, result.variants[0], xz, h, nullptr);
  EXPECT_DOUBLE_EQ(h[0], mean);
  EXPECT_DOUBLE_EQ(h[1], mean);
  EXPECT_EQ(result.rays.rays, 0);
}

void ExpectSameResult(const FitResult& a, const FitResult& b) {
  ASSERT_EQ(a.variants.size(), b.variants.size());
  EXPECT_EQ(a.rays.rays, b.rays.rays);
  for (std::size_t v = 0; v < a.variants.size(); ++v) {
    EXPECT_EQ(a.variants[v].placement_index, b.variants[v].placement_index);
    EXPECT_EQ(a.variants[v].score.score, b.variants[v].score.score);
    EXPECT_EQ(a.variants[v].offset_y, b.variants[v].offset_y);
    EXPECT_EQ(a.variants[v].correction.weights(), b.variants[v].correction.weights());
    EXPECT_EQ(a.variants[v].max_penetration_m, b.variants[v].max_penetration_m);
  }
}

TEST_F(Fitting, ResultsDoNotDependOnTheThreadCount) {
  const int truth = PlacementOn(terrain::TerrainKind::kSlopes, 0);
  const SyntheticWalk walk = MakeSyntheticWalk(24, {5.0, 5.0}, 4.0, 2);
  const FootSamples feet = WalkOn(
      walk, GroundUnder(*rc_, (*placements_)[static_cast<std::size_t>(truth)], walk), 0.003, 4);
  for (bool exhaustive : {false, true}) {
    terrain::FitOptions options;
    options.exhaustive = exhaustive;
    FitRunOptions one, two, small_chunks;
    one.threads = 1;
    two.threads = 2;
    small_chunks.threads = 2;
    FitResult r1, r2, r1_again;
    ASSERT_TRUE(FitSegment(*rc_, *placements_, feet, options, &r1, one).ok());
    ASSERT_TRUE(FitSegment(*rc_, *placements_, feet, options, &r2, two).ok());
    ASSERT_TRUE(FitSegment(*rc_, *placements_, feet, options, &r1_again, one).ok());
    ExpectSameResult(r1, r2);
    ExpectSameResult(r1, r1_again);
    EXPECT_EQ(r1.variants[0].placement_index, truth);
  }
}

TEST(FittingWithCoarseDetail, ResultsDoNotDependOnTheThreadCount) {
  // Maps finer than RaycasterOptions::coarse_cell_m: the prefilter casts against the coarse
  // level of detail (float ray distances); still the same result on 1 and 2 threads.
  TerrainRaycaster rc;
  for (int k = 0; k < 2; ++k) {
    ASSERT_TRUE(rc.AddHeightmap(terrain::GenerateTerrain(static_cast<terrain::TerrainKind>(k), 3,
                                                          200, 0.05))
                    .ok());
  }
  ASSERT_TRUE(rc.Commit().ok());
  ASSERT_EQ(rc.source(0).coarse_factor, 2);
  std::vector<Placement> placements;
  ASSERT_TRUE(terrain::SamplePatches(rc.Extents(), 3000, 4.0, 8, &placements).ok());
  const SyntheticWalk walk = MakeSyntheticWalk(31, {0.0, 0.0}, 2.5, 2);
  const FootSamples feet = WalkOn(walk, GroundUnder(rc, placements[17], walk), 0.002, 5);
  FitRunOptions one, two;
  one.threads = 1;
  two.threads = 2;
  FitResult r1, r2;
  ASSERT_TRUE(FitSegment(rc, placements, feet, terrain::FitOptions(), &r1, one).ok());
  ASSERT_TRUE(FitSegment(rc, placements, feet, terrain::FitOptions(), &r2, two).ok());
  ASSERT_FALSE(r1.flat);
  EXPECT_LT(r1.prefiltered, 3000);
  ExpectSameResult(r1, r2);
  EXPECT_EQ(r1.variants[0].placement_index, 17);
}

// Segments of real motion capture: CMU 01_01 (120 fps, walking, turning, jumping and
// climbing on a playground), 4 s windows every second, foot points at 30 fps from the contact
// labels of features/contacts.h; flight frames (no foot down) are airborne samples.
std::vector<FootSamples> CorpusSegments() {
  std::vector<FootSamples> segments;
  const std::string path = std::string(MOCAPFORGE_CORPUS_DIR) + "/cmu/01_01.bvh";
  formats::BvhReader reader;
  RawClip clip;
  if (!LoadRawClip(path, &reader, &clip).ok()) return segments;
  const std::array<int, 4> joints = {
      clip.skeleton.Find("LeftFoot"), clip.skeleton.Find("LeftToeBase"),
      clip.skeleton.Find("RightFoot"), clip.skeleton.Find("RightToeBase")};
  for (int j : joints) {
    if (j < 0) return segments;
  }
  const double metres_per_unit = 0.056444;  // CMU units (PFNN's factor)
  const int frames = clip.global.frames;
  const double fps = clip.file.fps();
  std::vector<Eigen::Vector3d> feet(static_cast<std::size_t>(frames) * 4);
  for (int f = 0; f < frames; ++f) {
    for (int k = 0; k < 4; ++k) {
      feet[static_cast<std::size_t>(f) * 4 + static_cast<std::size_t>(k)] =
          metres_per_unit *
          clip.global.position[clip.global.index(f, joints[static_cast<std::size_t>(k)])];
    }
  }
  std::vector<float> contacts;
  features::ContactDiagnostics diagnostics;
  features::DetectContacts(feet, {}, frames, fps, features::ContactOptions(), &contacts,
                           &diagnostics);
  std::vector<std::uint8_t> flight(static_cast<std::size_t>(frames), 0);
  for (int f = 0; f < frames; ++f) {
    bool any = false;
    for (int k = 0; k < 4; ++k)
      any = any || contacts[static_cast<std::size_t>(f) * 4 + static_cast<std::size_t>(k)] >= 0.5f;
    flight[static_cast<std::size_t>(f)] = any ? 0 : 1;
  }
  const int window = static_cast<int>(4.0 * fps), step = static_cast<int>(fps);
  const int stride = std::max(1, static_cast<int>(std::lround(fps / 30.0)));
  for (int begin = 0; begin + window <= frames; begin += step) {
    FootSamples s;
    terrain::FootSamplesFromJoints(feet, contacts, frames, begin, begin + window,
                                    diagnostics.planted_clearance_m, flight, stride, &s);
    segments.push_back(std::move(s));
  }
  return segments;
}

TEST_F(Fitting, CoarseToFineTopKEqualsExhaustiveOnRealisticSegments) {
  // Real segments (CorpusSegments) and synthetic walks: 10 captured on patches of the sources
  // (any kind), 10 on tilted, slightly bumpy floors, 3 mm of noise. Coarse-to-fine with the
  // default FitOptions (prefilter 16 points, coarse 32 points, keep 128) against exhaustive
  // scoring of all 2,000 placements; flat segments have nothing to compare and are skipped.
  // The bench (BM_TopKAgreement) measures the same on 20,000 placements.
  std::vector<FootSamples> segments = CorpusSegments();
  const std::size_t real = segments.size();
  ASSERT_GT(real, 0u) << "no segments from " MOCAPFORGE_CORPUS_DIR "/cmu/01_01.bvh (missing or unreadable)";
  terrain::TerrainRng rng(99);
  for (int s = 0; s < 20; ++s) {
    const SyntheticWalk walk = MakeSyntheticWalk(1000 + static_cast<std::uint64_t>(s), {0.0, 0.0}, 4.0, 2);
    std::vector<double> ground;
    if (s < 10) {
      const int truth = static_cast<int>(rng.Below(2000));
      ground = GroundUnder(*rc_, (*placements_)[static_cast<std::size_t>(truth)], walk);
    } else {
      const double gx = rng.Uniform(-0.05, 0.05), gz = rng.Uniform(0.03, 0.08);
      const double bump = rng.Uniform(0.0, 0.02), phase = rng.Uniform(0.0, 6.0);
      for (const Eigen::Vector2d& p : walk.xz) {
        ground.push_back(gx * p.x() + gz * p.y() +
                         bump * std::sin(1.3 * p.x() + phase) * std::cos(0.9 * p.y()));
      }
    }
    segments.push_back(WalkOn(walk, ground, 0.003, 50 + static_cast<std::uint64_t>(s)));
  }
  int agree[2] = {0, 0}, compared[2] = {0, 0}, first_agree = 0;
  double worst_contact = 0.0, worst_consistent = 0.0;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const int group = i < real ? 0 : 1;
    // The real clip is mostly on a flat floor: fit every window anyway (no flat shortcut),
    // the hardest case for pruning since many flat-ish patches score alike.
    terrain::FitOptions options;
    if (group == 0) options.flat_threshold_m = 0.0;
    terrain::FitOptions exhaustive = options;
    exhaustive.exhaustive = true;
    FitResult fast, full;
    ASSERT_TRUE(FitSegment(*rc_, *placements_, segments[i], options, &fast).ok());
    ASSERT_TRUE(FitSegment(*rc_, *placements_, segments[i], exhaustive, &full).ok());
    if (full.flat) continue;
    ASSERT_TRUE(full.exhaustive);
    ASSERT_FALSE(fast.exhaustive);
    ++compared[group];
    bool same = fast.variants.size() == full.variants.size();
    for (std::size_t v = 0; same && v < full.variants.size(); ++v) {
      same = fast.variants[v].placement_index == full.variants[v].placement_index;
    }
    agree[group] += same ? 1 : 0;
    first_agree += fast.variants[0].placement_index == full.variants[0].placement_index ? 1 : 0;
    // Every foot-down point within 1 mm of the corrected terrain, except where the capture
    // itself puts two foot-down heights at one place (within 2 mm: merged centres, matched on
    // average): there the tolerance grows by their difference.
    const FootSamples& feet = segments[i];
    std::vector<double> spread(feet.contact_xz.size(), 0.0);
    for (std::size_t a = 0; a < spread.size(); ++a) {
      for (std::size_t b = 0; b < spread.size(); ++b) {
        if ((feet.contact_xz[a] - feet.contact_xz[b]).norm() <= 0.002) {
          spread[a] = std::max(spread[a], std::fabs(feet.contact_y[a] - feet.contact_y[b]));
        }
      }
    }
    for (const terrain::TerrainVariant& v : fast.variants) {
      std::vector<double> h(feet.contact_xz.size());
      VariantHeights(*rc_, v, feet.contact_xz, h, nullptr);
      for (std::size_t c = 0; c < h.size(); ++c) {
        const double error = std::fabs(h[c] - feet.contact_y[c]);
        ASSERT_LT(error, 1e-3 + spread[c]) << "segment " << i << " contact " << c;
        worst_contact = std::max(worst_contact, error);
        if (spread[c] == 0.0) worst_consistent = std::max(worst_consistent, error);
      }
    }
  }
  std::cout << "worst contact error after correction " << 1000 * worst_contact
            << " mm; at points with no other foot-down height within 2 mm "
            << 1000 * worst_consistent << " mm\n";
  const int total_agree = agree[0] + agree[1], total = compared[0] + compared[1];
  const double rate = static_cast<double>(total_agree) / total;
  std::cout << "coarse-to-fine top-10 == exhaustive top-10: real " << agree[0] << "/" << compared[0]
            << " windows, synthetic " << agree[1] << "/" << compared[1] << "; all " << 100.0 * rate
            << "%; best patch equal on " << first_agree << "/" << total << "\n";
  RecordProperty("top_k_agreement_percent", static_cast<int>(std::lround(100.0 * rate)));
  EXPECT_GE(compared[1], 18);
  EXPECT_GE(rate, 0.9);
}

}  // namespace
}  // namespace mocapforge::terrain
