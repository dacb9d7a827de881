// Terrain height queries by Embree 3 ray casts (DESIGN.md section 4): one scene per terrain
// source (a heightmap as an Embree grid, two triangles per cell; or a validated triangle
// mesh), built once in robust mode; a patch placement is applied to the rays, never by
// building a scene. This header hides Embree (pimpl): raycaster.cc is the only file that
// includes its headers.
//
// Frames and units: metres, Y up. Heights() takes xz in the source's frame (a heightmap's
// frame has its sample (ix, iz) at origin + (ix, iz) * cell_m); the placement variants take
// xz in the patch frame (terrain/terrain_fit.h). A downward ray from above the source
// reports the top surface; its height is re-evaluated in double precision on the triangle
// hit, so heights are exact up to the float storage of the vertices.
//
// Thread-safety: Add*() and Commit() from one thread; after Commit(), every const query may
// be called from any number of threads at once (each thread keeps its own scratch memory).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "terrain/terrain_fit.h"
#include "formats/heightmap.h"
#include "formats/obj_mesh.h"
#include "formats/status.h"

namespace mocapforge::terrain {

// Ray counts of queries, accumulated across calls.
struct QueryStats {
  std::int64_t rays = 0;         // primary rays cast
  std::int64_t retried = 0;      // rays that missed and were cast again with a small xz offset
  std::int64_t retry_casts = 0;  // rays cast for those retries
  std::int64_t misses = 0;       // rays that found no surface even after the retries (NaN)

  void Add(const QueryStats& other) {
    rays += other.rays;
    retried += other.retried;
    retry_casts += other.retry_casts;
    misses += other.misses;
  }
};

// How a batch of rays is handed to Embree, after sorting by the Morton code of their
// source-frame xz (neighbours in the batch are neighbours on the ground).
enum class RayBatchMode : std::uint8_t {
  kPacket16 = 0,  // rtcIntersect16, 16 rays per call (default: fastest measured)
  kStream,        // rtcIntersect1M over the sorted batch
  kSingle,        // rtcIntersect1, one ray per call (reference and benchmarks)
};

// Which scene of a source a query uses. kCoarse is a heightmap's coarse level of detail (see
// RaycasterOptions::coarse_cell_m): approximate heights, several times faster rays, for the
// fitter's coarse pass. Sources without one (meshes, coarse heightmaps) answer kCoarse
// queries from their full scene.
enum class Detail : std::uint8_t { kFull = 0, kCoarse };

struct RaycasterOptions {
  // Embree's own worker threads ("threads=N" in the device config; they build the scenes).
  // 1 keeps Embree from oversubscribing the OpenMP threads that cast the rays. 0 = Embree's
  // default (every hardware thread).
  int device_threads = 1;
  RayBatchMode mode = RayBatchMode::kPacket16;
  bool sort_rays = true;  // Morton-sort each batch (off only to measure what it buys)
  // A ray that misses (e.g. exactly on the outer edge or corner of a source) is cast again up
  // to max_retries times, offset by retry_offset_m along x and z in the order (+,+), (-,+),
  // (-,-), (+,-), then along +x, +z, -x, -z (larger offsets after 8); its height is then
  // evaluated on the hit triangle at the original xz.
  double retry_offset_m = 1e-4;
  int max_retries = 4;
  double ray_margin_m = 1.0;  // rays start this far above the source's highest point
  // A heightmap with cells finer than this (at most half) also gets a coarse level of detail:
  // every f-th sample along x and z (f = floor(coarse_cell_m / cell_m) >= 2, the last row and
  // column always kept), cast as an Embree grid; its heights are the float ray distances.
  // Ray cost grows with the triangle count (memory-bound), so the fitter's prefilter uses it.
  // 0.1 m keeps the ranking of patches under flat-floor segments (0.2 m loses it). 0 = none.
  double coarse_cell_m = 0.1;

  Status Check() const;
};

enum class SourceKind : std::uint8_t { kHeightmap, kMesh };

struct SourceInfo {
  SourceKind kind = SourceKind::kHeightmap;
  terrain::SourceExtent extent;  // xz bounds, source frame
  double min_y = 0.0, max_y = 0.0;
  std::size_t triangles = 0;
  int coarse_factor = 1;  // sample step of the coarse level of detail; 1 = none
};

class TerrainRaycaster {
 public:
  // Creates the Embree device. A failure is reported by the first Add*() or Commit().
  explicit TerrainRaycaster(const RaycasterOptions& options = {});
  ~TerrainRaycaster();
  TerrainRaycaster(TerrainRaycaster&&) noexcept;
  TerrainRaycaster& operator=(TerrainRaycaster&&) noexcept;
  TerrainRaycaster(const TerrainRaycaster&) = delete;
  TerrainRaycaster& operator=(const TerrainRaycaster&) = delete;

  // Adds a source; its index is the number of sources added before it. The data is copied.
  Status AddHeightmap(const formats::Heightmap& heightmap, std::string_view name = "heightmap");
  // Validates the mesh first (formats::ValidateTriangleMesh: NaN and degenerate triangles are
  // errors, since Embree would silently drop them).
  Status AddMesh(const formats::TriangleMesh& mesh, std::string_view name = "mesh");
  // Builds every scene added since the last Commit(). Queries need a committed source.
  Status Commit();

  int source_count() const;
  const SourceInfo& source(int index) const;
  std::vector<terrain::SourceExtent> Extents() const;
  const RaycasterOptions& options() const;

  // Height of the top surface under each xz (source frame); NaN where nothing is hit.
  // out_heights.size() == xz_source.size(). stats may be null.
  void Heights(int source, std::span<const Eigen::Vector2d> xz_source,
               std::span<double> out_heights, QueryStats* stats,
               Detail detail = Detail::kFull) const;

  // The same under a placement: xz in the patch frame.
  void HeightsUnderPlacement(const terrain::Placement& placement,
                             std::span<const Eigen::Vector2d> xz_patch,
                             std::span<double> out_heights, QueryStats* stats) const;

  // Many placements at once over the same points, sorted and cast together (the fitter's
  // batch): out_heights is [placements.size()][xz_patch.size()].
  void HeightsUnderPlacements(std::span<const terrain::Placement> placements,
                              std::span<const Eigen::Vector2d> xz_patch,
                              std::span<double> out_heights, QueryStats* stats,
                              Detail detail = Detail::kFull) const;

  // Ceilings: height of the first surface above each point (x, y, z) of the source frame, by
  // upward rays; +inf where there is none. No retries (a miss means an open sky).
  void UpwardHits(int source, std::span<const Eigen::Vector3d> from_source,
                  std::span<double> out_heights, QueryStats* stats) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mocapforge::terrain
