// Embree 3 terrain ray caster (terrain/raycaster.h). The only file that includes Embree.
//
// A heightmap's full-detail scene is an Embree grid (RTC_GEOMETRY_TYPE_GRID): measured on the
// generated maps (513 x 513 samples), its rays are 17% faster than the same surface as a
// triangle mesh and its scene builds 12x faster (16 ms against 200 ms a map). Embree splits
// each grid quad along its (1, 0)-(0, 1) diagonal, so the vertices are stored with x reversed
// (column a of the grid is sample ix = width - 1 - a): the surface is then the documented
// triangulation, split along (ix, iz)-(ix + 1, iz + 1).
//
// Each batch of rays is sorted by the Morton code of its xz in the source's frame (LSD radix
// sort), so consecutive rays are neighbours on the ground and a 16-ray packet walks one
// small part of the BVH; measured on the terrain benchmark this is 3x faster than casting in
// input order. Scenes are robust (watertight, RTC_SCENE_FLAG_ROBUST): a ray through a shared
// edge hits one of its triangles. The hit height is recomputed in double on the triangle that
// was hit (exactly, from the grid, for heightmaps), so results do not depend on Embree's float
// ray distance or on how rays were grouped into packets.
#include "terrain/raycaster.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>
#include <utility>

#include "terrain/morton.h"

namespace mocapforge::terrain {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct DeviceDeleter {
  void operator()(RTCDeviceTy* device) const { rtcReleaseDevice(device); }
};
struct SceneDeleter {
  void operator()(RTCSceneTy* scene) const { rtcReleaseScene(scene); }
};
using DeviceHandle = std::unique_ptr<RTCDeviceTy, DeviceDeleter>;
using SceneHandle = std::unique_ptr<RTCSceneTy, SceneDeleter>;

const char* ErrorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "error";
}

struct Source {
  SourceInfo info;
  std::string name;
  SceneHandle scene;
  bool committed = false;
  // Rays are cast in a local frame: source frame minus (local_x, local_z). For heightmaps this
  // is the origin, so float ray coordinates keep their precision far from (0, 0).
  double local_x = 0.0, local_z = 0.0;
  // Heightmaps: grid size and cell; the heights are the y of `vertices`.
  int width = 0, depth = 0;
  double cell_m = 1.0, inv_cell_m = 1.0;
  // Buffers shared with Embree: vertices xyz in the local frame (+1 float of padding, since
  // Embree reads 16 bytes at the last vertex) and, for meshes, triangle indices. A heightmap's
  // sample (ix, iz) is vertex HeightmapVertex(ix, iz): rows of z, x reversed in each row.
  std::vector<float> vertices;
  std::vector<std::uint32_t> indices;
  std::size_t HeightmapVertex(int ix, int iz) const {
    return static_cast<std::size_t>(iz) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(width - 1 - ix);
  }
  // The coarse level of detail of a heightmap (null if none): an Embree grid over every
  // coarse_factor-th sample, vertices shared with Embree.
  SceneHandle coarse_scene;
  std::vector<float> coarse_vertices;
  int coarse_width = 0, coarse_depth = 0;
  // Downward rays start at ray_top_y and reach ray_length.
  float ray_top_y = 0.0f, ray_length = 0.0f;
  // Morton quantisation of local xz.
  double morton_min_x = 0.0, morton_min_z = 0.0, morton_scale_x = 0.0, morton_scale_z = 0.0;
};

// Height of `source`'s surface at local (x, z), in double: for a mesh on its triangle `prim`
// (NaN for a (near) vertical triangle, where the caller falls back to the ray distance); for a
// heightmap on the triangle of the cell under (x, z) (a vertical ray hits the surface right
// below its origin; on a cell edge both sides agree), whatever `prim` is.
double TriangleHeight(const Source& s, unsigned prim, double x, double z) {
  if (s.info.kind == SourceKind::kHeightmap) {
    const double fx = x * s.inv_cell_m, fz = z * s.inv_cell_m;
    // Clamped: retried rays at the outer edge may be a hair outside.
    const int ix = std::clamp(static_cast<int>(std::floor(fx)), 0, s.width - 2);
    const int iz = std::clamp(static_cast<int>(std::floor(fz)), 0, s.depth - 2);
    auto height = [&](int dx, int dz) {
      return static_cast<double>(s.vertices[3 * s.HeightmapVertex(ix + dx, iz + dz) + 1]);
    };
    const double h00 = height(0, 0), h10 = height(1, 0), h01 = height(0, 1),
                 h11 = height(1, 1);
    const double u = fx - ix;
    const double w = fz - iz;
    // Triangle (ix, iz), (ix, iz+1), (ix+1, iz+1) where w >= u; (ix, iz), (ix+1, iz+1),
    // (ix+1, iz) where u >= w.
    if (w >= u) return h00 + u * (h11 - h01) + w * (h01 - h00);
    return h00 + u * (h10 - h00) + w * (h11 - h10);
  }
  const std::uint32_t* t = &s.indices[3 * static_cast<std::size_t>(prim)];
  const float* p0 = &s.vertices[3 * static_cast<std::size_t>(t[0])];
  const float* p1 = &s.vertices[3 * static_cast<std::size_t>(t[1])];
  const float* p2 = &s.vertices[3 * static_cast<std::size_t>(t[2])];
  const double x0 = p0[0], y0 = p0[1], z0 = p0[2];
  const double x1 = p1[0], y1 = p1[1], z1 = p1[2];
  const double x2 = p2[0], y2 = p2[1], z2 = p2[2];
  const double ax = x1 - x0, ay = y1 - y0, az = z1 - z0;
  const double bx = x2 - x0, by = y2 - y0, bz = z2 - z0;
  const double det = ax * bz - bx * az;  // twice the signed area of the xz projection
  const double scale = std::max(ax * ax + az * az, bx * bx + bz * bz);
  if (!(std::fabs(det) > 1e-9 * scale)) return kNaN;
  const double px = x - x0, pz = z - z0;
  const double u = (px * bz - bx * pz) / det;
  const double v = (ax * pz - px * az) / det;
  return y0 + u * ay + v * by;
}

std::uint32_t Morton(const Source& s, double x, double z) {
  const double fx = std::clamp((x - s.morton_min_x) * s.morton_scale_x, 0.0, 65535.0);
  const double fz = std::clamp((z - s.morton_min_z) * s.morton_scale_z, 0.0, 65535.0);
  return MortonCode(static_cast<std::uint32_t>(fx), static_cast<std::uint32_t>(fz));
}

// Sorts keys by their high 32 bits (LSD radix, 8-bit digits; digits equal in every key are
// skipped). Stable, so equal codes keep their index order.
void RadixSortHigh32(std::vector<std::uint64_t>* keys, std::vector<std::uint64_t>* tmp) {
  const std::size_t n = keys->size();
  tmp->resize(n);
  for (int shift = 32; shift < 64; shift += 8) {
    std::size_t count[256] = {};
    for (std::uint64_t k : *keys) ++count[(k >> shift) & 0xFF];
    if (count[((*keys)[0] >> shift) & 0xFF] == n) continue;
    std::size_t offset = 0;
    for (std::size_t& c : count) {
      const std::size_t next = offset + c;
      c = offset;
      offset = next;
    }
    for (std::uint64_t k : *keys) (*tmp)[count[(k >> shift) & 0xFF]++] = k;
    keys->swap(*tmp);
  }
}

// Per-thread scratch memory, reused across calls.
struct Scratch {
  std::vector<std::uint64_t> keys, tmp;
  std::vector<float> lx, lz;
  std::vector<std::uint32_t> retry;
  std::vector<RTCRayHit> stream;
  std::vector<Eigen::Vector2d> xz;
  std::vector<std::uint32_t> out_index;
};
Scratch& ThreadScratch() {
  thread_local Scratch scratch;
  return scratch;
}

struct Batch {
  const Eigen::Vector2d* xz = nullptr;  // source frame
  std::size_t n = 0;
  const double* from_y = nullptr;  // upward rays: start heights; null for downward rays
  double* out = nullptr;
  const std::uint32_t* out_index = nullptr;  // out[out_index[i]] for ray i; null = out[i]
  bool coarse = false;                       // the coarse scene, heights from the ray distance
};

void InitRay(const Source& s, float x, float z, const double* from_y, std::size_t i, float* ox,
             float* oy, float* oz, float* dy, float* tfar) {
  *ox = x;
  *oz = z;
  if (from_y == nullptr) {
    *oy = s.ray_top_y;
    *dy = -1.0f;
    *tfar = s.ray_length;
  } else {
    *oy = static_cast<float>(from_y[i]);
    *dy = 1.0f;
    *tfar = std::numeric_limits<float>::infinity();
  }
}

// Height at ray i from a hit of triangle prim at distance t (for the vertical fallback).
double HitHeight(const Source& s, const Batch& b, std::size_t i, unsigned prim, float t) {
  if (b.coarse) return static_cast<double>(s.ray_top_y) - static_cast<double>(t);
  const double lx = b.xz[i].x() - s.local_x;
  const double lz = b.xz[i].y() - s.local_z;
  const double h = TriangleHeight(s, prim, lx, lz);
  if (!std::isnan(h)) return h;
  const double distance = t;
  return b.from_y == nullptr ? static_cast<double>(s.ray_top_y) - distance : b.from_y[i] + distance;
}

// A single vertical ray at local (x, z) for ray i of a batch (from_y as in InitRay), with
// no hit yet.
void InitRayHit(const Source& s, float x, float z, const double* from_y, std::size_t i,
                unsigned id, RTCRayHit* r) {
  InitRay(s, x, z, from_y, i, &r->ray.org_x, &r->ray.org_y, &r->ray.org_z, &r->ray.dir_y,
          &r->ray.tfar);
  r->ray.dir_x = 0.0f;
  r->ray.dir_z = 0.0f;
  r->ray.tnear = 0.0f;
  r->ray.time = 0.0f;
  r->ray.mask = 0xFFFFFFFFu;
  r->ray.id = id;
  r->ray.flags = 0;
  r->hit.geomID = RTC_INVALID_GEOMETRY_ID;
  r->hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

// Where the hits of one batch go: heights to the caller's order, downward misses kept in
// the scratch for the retries, upward misses +inf (nothing above).
struct BatchResults {
  const Source& s;
  const Batch& b;
  Scratch& sc;
  void Write(std::size_t i, double h) const { b.out[b.out_index != nullptr ? b.out_index[i] : i] = h; }
  void Take(std::size_t i, unsigned geom_id, unsigned prim_id, float tfar) const {
    if (geom_id != RTC_INVALID_GEOMETRY_ID) {
      Write(i, HitHeight(s, b, i, prim_id, tfar));
    } else if (b.from_y != nullptr) {
      Write(i, kInf);
    } else {
      sc.retry.push_back(static_cast<std::uint32_t>(i));
    }
  }
};

}  // namespace

struct TerrainRaycaster::Impl {
  RaycasterOptions options;
  DeviceHandle device;
  Status device_status;
  std::mutex error_mutex;
  std::string errors;  // messages from the error callback not yet reported
  std::vector<std::unique_ptr<Source>> sources;

  static void OnError(void* user, RTCError code, const char* message) {
    Impl* impl = static_cast<Impl*>(user);
    const std::lock_guard<std::mutex> lock(impl->error_mutex);
    if (!impl->errors.empty()) impl->errors += "; ";
    impl->errors += ErrorName(code);
    if (message != nullptr && *message != '\0') {
      impl->errors += ": ";
      impl->errors += message;
    }
  }

  // The errors Embree reported since the last call, as a Status naming `what`.
  Status TakeErrors(std::string_view what) {
    const RTCError code = rtcGetDeviceError(device.get());
    std::string message;
    {
      const std::lock_guard<std::mutex> lock(error_mutex);
      message.swap(errors);
    }
    if (code == RTC_ERROR_NONE && message.empty()) return Status::Ok();
    if (message.empty()) message = ErrorName(code);
    return Status::Error(code == RTC_ERROR_OUT_OF_MEMORY ? ErrorKind::kIo : ErrorKind::kInternal,
                         std::string(what) + ": Embree: " + message);
  }

  Status AddSource(std::unique_ptr<Source> s) {
    if (!device_status.ok()) return device_status;
    RTCScene scene = rtcNewScene(device.get());
    if (scene == nullptr) return TakeErrors(s->name);
    s->scene.reset(scene);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
    const bool grid = s->info.kind == SourceKind::kHeightmap;
    RTCGeometry geometry =
        rtcNewGeometry(device.get(), grid ? RTC_GEOMETRY_TYPE_GRID : RTC_GEOMETRY_TYPE_TRIANGLE);
    if (geometry == nullptr) return TakeErrors(s->name);
    const std::size_t vertex_count = (s->vertices.size() - 1) / 3;
    rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                               s->vertices.data(), 0, 3 * sizeof(float), vertex_count);
    if (grid) {
      // Tiles of at most kMaxGridSamples samples a side (RTCGrid's 16-bit sizes), sharing
      // their edge samples.
      constexpr int kMaxGridSamples = 32767;
      auto starts = [](int samples) {
        std::vector<int> begin;
        for (int b = 0; b < samples - 1; b += kMaxGridSamples - 1) begin.push_back(b);
        return begin;
      };
      const std::vector<int> as = starts(s->width), bs = starts(s->depth);
      auto* g = static_cast<RTCGrid*>(rtcSetNewGeometryBuffer(
          geometry, RTC_BUFFER_TYPE_GRID, 0, RTC_FORMAT_GRID, sizeof(RTCGrid),
          as.size() * bs.size()));
      if (g == nullptr) return TakeErrors(s->name);
      for (int b : bs) {
        for (int a : as) {
          g->startVertexID = static_cast<unsigned>(static_cast<std::size_t>(b) * s->width + a);
          g->stride = static_cast<unsigned>(s->width);
          g->width = static_cast<unsigned short>(std::min(kMaxGridSamples, s->width - a));
          g->height = static_cast<unsigned short>(std::min(kMaxGridSamples, s->depth - b));
          ++g;
        }
      }
    } else {
      rtcSetSharedGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                 s->indices.data(), 0, 3 * sizeof(std::uint32_t),
                                 s->indices.size() / 3);
    }
    rtcCommitGeometry(geometry);
    rtcAttachGeometryByID(scene, geometry, 0);
    rtcReleaseGeometry(geometry);
    if (Status st = TakeErrors(s->name); !st.ok()) return st;
    if (!s->coarse_vertices.empty()) {
      RTCScene coarse = rtcNewScene(device.get());
      if (coarse == nullptr) return TakeErrors(s->name);
      s->coarse_scene.reset(coarse);
      rtcSetSceneFlags(coarse, RTC_SCENE_FLAG_ROBUST);
      rtcSetSceneBuildQuality(coarse, RTC_BUILD_QUALITY_MEDIUM);
      RTCGeometry coarse_grid = rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_GRID);
      if (coarse_grid == nullptr) return TakeErrors(s->name);
      rtcSetSharedGeometryBuffer(coarse_grid, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                 s->coarse_vertices.data(), 0, 3 * sizeof(float),
                                 (s->coarse_vertices.size() - 1) / 3);
      auto* g = static_cast<RTCGrid*>(rtcSetNewGeometryBuffer(coarse_grid, RTC_BUFFER_TYPE_GRID, 0,
                                                              RTC_FORMAT_GRID, sizeof(RTCGrid), 1));
      if (g != nullptr) {
        g->startVertexID = 0;
        g->stride = static_cast<unsigned>(s->coarse_width);
        g->width = static_cast<unsigned short>(s->coarse_width);
        g->height = static_cast<unsigned short>(s->coarse_depth);
      }
      rtcCommitGeometry(coarse_grid);
      rtcAttachGeometryByID(coarse, coarse_grid, 0);
      rtcReleaseGeometry(coarse_grid);
      if (Status st = TakeErrors(s->name); !st.ok()) return st;
    }
    // Ray set-up and Morton quantisation in the local frame.
    const double top = s->info.max_y + options.ray_margin_m;
    s->ray_top_y = static_cast<float>(top);
    s->ray_length = static_cast<float>(top - s->info.min_y + options.ray_margin_m);
    s->morton_min_x = s->info.extent.min_x - s->local_x;
    s->morton_min_z = s->info.extent.min_z - s->local_z;
    const double ex = s->info.extent.max_x - s->info.extent.min_x;
    const double ez = s->info.extent.max_z - s->info.extent.min_z;
    s->morton_scale_x = ex > 0.0 ? 65535.0 / ex : 0.0;
    s->morton_scale_z = ez > 0.0 ? 65535.0 / ez : 0.0;
    sources.push_back(std::move(s));
    return Status::Ok();
  }

  // Casts one batch of rays into one source: local coordinates, Morton sort, the batch in
  // the configured mode, then retries of the downward misses.
  void Cast(const Source& s, const Batch& b, QueryStats* stats) const {
    if (b.n == 0) return;
    Scratch& sc = ThreadScratch();
    const bool sorted = SortRays(s, b, &sc);
    sc.retry.clear();
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags =
        sorted ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    RTCScene scene = b.coarse && s.coarse_scene ? s.coarse_scene.get() : s.scene.get();
    const BatchResults results{s, b, sc};
    switch (options.mode) {
      case RayBatchMode::kPacket16:
        CastPackets16(scene, &context, results);
        break;
      case RayBatchMode::kStream:
        CastStream(scene, &context, results);
        break;
      case RayBatchMode::kSingle:
        for (std::size_t j = 0; j < b.n; ++j) {
          const std::size_t i = static_cast<std::uint32_t>(sc.keys[j]);
          RTCRayHit r;
          InitRayHit(s, sc.lx[i], sc.lz[i], b.from_y, i, 0, &r);
          rtcIntersect1(scene, &context, &r);
          results.Take(i, r.hit.geomID, r.hit.primID, r.ray.tfar);
        }
        break;
    }
    QueryStats local;
    local.rays = static_cast<std::int64_t>(b.n);
    Retry(scene, results, &local);
    if (stats != nullptr) stats->Add(local);
  }

  // Local xz of every ray in sc->lx, sc->lz and the visiting order in the low 32 bits of
  // sc->keys, Morton-sorted when sorting is on and the batch is large enough (returned).
  bool SortRays(const Source& s, const Batch& b, Scratch* sc) const {
    const std::size_t n = b.n;
    sc->lx.resize(n);
    sc->lz.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      sc->lx[i] = static_cast<float>(b.xz[i].x() - s.local_x);
      sc->lz[i] = static_cast<float>(b.xz[i].y() - s.local_z);
    }
    sc->keys.resize(n);
    const bool sorted = options.sort_rays && n > 16;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint64_t code =
          sorted ? Morton(s, static_cast<double>(sc->lx[i]), static_cast<double>(sc->lz[i])) : 0;
      sc->keys[i] = (code << 32) | i;
    }
    if (sorted) RadixSortHigh32(&sc->keys, &sc->tmp);
    return sorted;
  }

  // The batch in packets of 16 (the last one padded with its last ray, masked off).
  static void CastPackets16(RTCScene scene, RTCIntersectContext* context, const BatchResults& r) {
    const Source& s = r.s;
    const Batch& b = r.b;
    const Scratch& sc = r.sc;
    alignas(64) RTCRayHit16 rh;
    alignas(64) int valid[16];
    for (std::size_t start = 0; start < b.n; start += 16) {
      const std::size_t lanes = std::min<std::size_t>(16, b.n - start);
      for (std::size_t k = 0; k < 16; ++k) {
        const std::size_t i = static_cast<std::uint32_t>(sc.keys[start + std::min(k, lanes - 1)]);
        valid[k] = k < lanes ? -1 : 0;
        float dy = 0.0f;
        InitRay(s, sc.lx[i], sc.lz[i], b.from_y, i, &rh.ray.org_x[k], &rh.ray.org_y[k],
                &rh.ray.org_z[k], &dy, &rh.ray.tfar[k]);
        rh.ray.dir_x[k] = 0.0f;
        rh.ray.dir_y[k] = dy;
        rh.ray.dir_z[k] = 0.0f;
        rh.ray.tnear[k] = 0.0f;
        rh.ray.time[k] = 0.0f;
        rh.ray.mask[k] = 0xFFFFFFFFu;
        rh.ray.id[k] = static_cast<unsigned>(k);
        rh.ray.flags[k] = 0;
        rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene, context, &rh);
      for (std::size_t k = 0; k < lanes; ++k) {
        const std::size_t i = static_cast<std::uint32_t>(sc.keys[start + k]);
        r.Take(i, rh.hit.geomID[k], rh.hit.primID[k], rh.ray.tfar[k]);
      }
    }
  }

  // The batch as one stream (rtcIntersect1M).
  static void CastStream(RTCScene scene, RTCIntersectContext* context, const BatchResults& r) {
    Scratch& sc = r.sc;
    const std::size_t n = r.b.n;
    sc.stream.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t i = static_cast<std::uint32_t>(sc.keys[j]);
      InitRayHit(r.s, sc.lx[i], sc.lz[i], r.b.from_y, i, static_cast<unsigned>(j), &sc.stream[j]);
    }
    rtcIntersect1M(scene, context, sc.stream.data(), static_cast<unsigned>(n), sizeof(RTCRayHit));
    for (std::size_t j = 0; j < n; ++j) {
      const RTCRayHit& h = sc.stream[j];
      r.Take(static_cast<std::uint32_t>(sc.keys[j]), h.hit.geomID, h.hit.primID, h.ray.tfar);
    }
  }

  // Retries of the downward misses: the same ray moved by a tiny offset; the height is
  // evaluated on the triangle hit, at the original xz (exact for a continuous surface).
  // Diagonals first: from any point on an edge or corner of a source one of them is inside.
  // A ray that misses every retry gets NaN.
  void Retry(RTCScene scene, const BatchResults& r, QueryStats* local) const {
    static constexpr double kDirections[8][2] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1},
                                                 {1, 0}, {0, 1},  {-1, 0},  {0, -1}};
    const Source& s = r.s;
    const Batch& b = r.b;
    RTCIntersectContext single;
    rtcInitIntersectContext(&single);
    for (std::uint32_t i : r.sc.retry) {
      ++local->retried;
      bool hit = false;
      for (int attempt = 0; attempt < options.max_retries && !hit; ++attempt) {
        const double* d = kDirections[attempt % 8];
        const double scale = options.retry_offset_m * (1 + attempt / 8);
        RTCRayHit h;
        InitRayHit(s, static_cast<float>(b.xz[i].x() - s.local_x + scale * d[0]),
                   static_cast<float>(b.xz[i].y() - s.local_z + scale * d[1]), nullptr, i, 0, &h);
        rtcIntersect1(scene, &single, &h);
        ++local->retry_casts;
        if (h.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
          r.Write(i, HitHeight(s, b, i, h.hit.primID, h.ray.tfar));
          hit = true;
        }
      }
      if (!hit) {
        r.Write(i, kNaN);
        ++local->misses;
      }
    }
  }

  // The source to query, or null (with NaN written) when the index is bad or uncommitted.
  const Source* Queryable(int source, std::size_t n, double* out, QueryStats* stats) const {
    const bool ok = source >= 0 && static_cast<std::size_t>(source) < sources.size() &&
                    sources[static_cast<std::size_t>(source)]->committed;
    assert(ok && "TerrainRaycaster: query of an unknown or uncommitted source");
    if (ok) return sources[static_cast<std::size_t>(source)].get();
    std::fill(out, out + n, kNaN);
    if (stats != nullptr) {
      stats->rays += static_cast<std::int64_t>(n);
      stats->misses += static_cast<std::int64_t>(n);
    }
    return nullptr;
  }
};

Status RaycasterOptions::Check() const {
  std::string problems;
  auto add = [&](const char* p) {
    if (!problems.empty()) problems += '\n';
    problems += p;
  };
  if (device_threads < 0) add("device_threads must be >= 0 (0 = Embree's default)");
  if (!(retry_offset_m > 0.0) || !std::isfinite(retry_offset_m)) add("retry_offset_m must be > 0");
  if (max_retries < 0) add("max_retries must be >= 0");
  if (!(ray_margin_m > 0.0) || !std::isfinite(ray_margin_m)) add("ray_margin_m must be > 0");
  if (!(coarse_cell_m >= 0.0) || !std::isfinite(coarse_cell_m)) {
    add("coarse_cell_m must be >= 0 (0 = no coarse level of detail)");
  }
  if (problems.empty()) return Status::Ok();
  return Status::Error(ErrorKind::kConfig, "raycaster options: " + problems);
}

TerrainRaycaster::TerrainRaycaster(const RaycasterOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  impl_->device_status = options.Check();
  if (!impl_->device_status.ok()) return;
  const std::string config =
      options.device_threads > 0 ? "threads=" + std::to_string(options.device_threads) : "";
  RTCDevice device = rtcNewDevice(config.empty() ? nullptr : config.c_str());
  if (device == nullptr) {
    impl_->device_status =
        Status::Error(ErrorKind::kInternal, std::string("cannot create the Embree device: ") +
                                                ErrorName(rtcGetDeviceError(nullptr)));
    return;
  }
  impl_->device.reset(device);
  rtcSetDeviceErrorFunction(device, &Impl::OnError, impl_.get());
}

TerrainRaycaster::~TerrainRaycaster() {
  if (impl_ != nullptr) impl_->sources.clear();  // scenes before the device
}
TerrainRaycaster::TerrainRaycaster(TerrainRaycaster&&) noexcept = default;
TerrainRaycaster& TerrainRaycaster::operator=(TerrainRaycaster&&) noexcept = default;

Status TerrainRaycaster::AddHeightmap(const formats::Heightmap& map, std::string_view name) {
  const std::string where(name);
  if (map.width < 2 || map.depth < 2 ||
      map.heights.size() != static_cast<std::size_t>(map.width) * map.depth) {
    return Status::Error(ErrorKind::kBadInput,
                         where +
                             ": heightmap needs at least 2 x 2 samples and width * depth "
                             "heights");
  }
  if (!(map.cell_m > 0.0) || !std::isfinite(map.cell_m) || !std::isfinite(map.origin_x) ||
      !std::isfinite(map.origin_z)) {
    return Status::Error(ErrorKind::kBadInput,
                         where + ": heightmap cell size must be > 0 and its origin finite");
  }
  const std::uint64_t triangles =
      2ull * static_cast<std::uint64_t>(map.width - 1) * static_cast<std::uint64_t>(map.depth - 1);
  if (triangles > 0xFFFFFFF0ull) {
    return Status::Error(ErrorKind::kBadInput, where + ": heightmap too large to ray trace");
  }
  auto s = std::make_unique<Source>();
  s->name = where;
  s->info.kind = SourceKind::kHeightmap;
  s->info.extent = {map.origin_x, map.origin_z, map.max_x(), map.max_z()};
  s->info.triangles = static_cast<std::size_t>(triangles);
  s->local_x = map.origin_x;
  s->local_z = map.origin_z;
  s->width = map.width;
  s->depth = map.depth;
  s->cell_m = map.cell_m;
  s->inv_cell_m = 1.0 / map.cell_m;
  s->vertices.resize(3 * map.heights.size() + 1, 0.0f);
  double min_y = kInf, max_y = -kInf;
  for (int iz = 0; iz < map.depth; ++iz) {
    for (int ix = 0; ix < map.width; ++ix) {
      const float h = map.heights[static_cast<std::size_t>(iz) * map.width + ix];
      if (!std::isfinite(h)) {
        return Status::Error(ErrorKind::kBadInput, where + ": height at row " +
                                                       std::to_string(iz + 1) + ", column " +
                                                       std::to_string(ix + 1) + " is not finite");
      }
      const std::size_t v = s->HeightmapVertex(ix, iz);
      s->vertices[3 * v] = static_cast<float>(ix * map.cell_m);
      s->vertices[3 * v + 1] = h;
      s->vertices[3 * v + 2] = static_cast<float>(iz * map.cell_m);
      min_y = std::min(min_y, static_cast<double>(h));
      max_y = std::max(max_y, static_cast<double>(h));
    }
  }
  s->info.min_y = min_y;
  s->info.max_y = max_y;
  // The coarse level of detail: samples 0, f, 2f, ... and the last one along each axis.
  const int factor = impl_->options.coarse_cell_m > 0.0
                         ? static_cast<int>(std::floor(impl_->options.coarse_cell_m / map.cell_m))
                         : 1;
  if (factor >= 2) {
    auto axis = [factor](int n) {
      std::vector<int> samples;
      for (int i = 0; i < n - 1; i += factor) samples.push_back(i);
      samples.push_back(n - 1);
      return samples;
    };
    const std::vector<int> xs = axis(map.width), zs = axis(map.depth);
    if (xs.size() >= 2 && zs.size() >= 2 && xs.size() <= 32767 && zs.size() <= 32767) {
      s->info.coarse_factor = factor;
      s->coarse_width = static_cast<int>(xs.size());
      s->coarse_depth = static_cast<int>(zs.size());
      s->coarse_vertices.reserve(3 * xs.size() * zs.size() + 1);
      for (int iz : zs) {
        for (int ix : xs) {
          const std::size_t v = s->HeightmapVertex(ix, iz);
          s->coarse_vertices.insert(
              s->coarse_vertices.end(),
              {s->vertices[3 * v], s->vertices[3 * v + 1], s->vertices[3 * v + 2]});
        }
      }
      s->coarse_vertices.push_back(0.0f);
    }
  }
  return impl_->AddSource(std::move(s));
}

Status TerrainRaycaster::AddMesh(const formats::TriangleMesh& mesh, std::string_view name) {
  if (Status st = formats::ValidateTriangleMesh(mesh, name); !st.ok()) return st;
  if (mesh.vertex_count() > 0xFFFFFFF0ull || mesh.triangle_count() > 0xFFFFFFF0ull) {
    return Status::Error(ErrorKind::kBadInput, std::string(name) + ": mesh too large");
  }
  auto s = std::make_unique<Source>();
  s->name = std::string(name);
  s->info.kind = SourceKind::kMesh;
  s->info.triangles = mesh.triangle_count();
  s->vertices.reserve(mesh.xyz.size() + 1);
  s->vertices.assign(mesh.xyz.begin(), mesh.xyz.end());
  s->vertices.push_back(0.0f);
  s->indices = mesh.indices;
  // Bounds of the vertices that triangles use.
  double min_x = kInf, min_y = kInf, min_z = kInf, max_x = -kInf, max_y = -kInf, max_z = -kInf;
  for (std::uint32_t v : mesh.indices) {
    const float* p = &mesh.xyz[3 * static_cast<std::size_t>(v)];
    min_x = std::min(min_x, static_cast<double>(p[0]));
    max_x = std::max(max_x, static_cast<double>(p[0]));
    min_y = std::min(min_y, static_cast<double>(p[1]));
    max_y = std::max(max_y, static_cast<double>(p[1]));
    min_z = std::min(min_z, static_cast<double>(p[2]));
    max_z = std::max(max_z, static_cast<double>(p[2]));
  }
  s->info.extent = {min_x, min_z, max_x, max_z};
  s->info.min_y = min_y;
  s->info.max_y = max_y;
  return impl_->AddSource(std::move(s));
}

Status TerrainRaycaster::Commit() {
  if (!impl_->device_status.ok()) return impl_->device_status;
  for (const std::unique_ptr<Source>& s : impl_->sources) {
    if (s->committed) continue;
    rtcCommitScene(s->scene.get());
    if (s->coarse_scene) rtcCommitScene(s->coarse_scene.get());
    if (Status st = impl_->TakeErrors(s->name); !st.ok()) return st;
    s->committed = true;
  }
  return Status::Ok();
}

int TerrainRaycaster::source_count() const { return static_cast<int>(impl_->sources.size()); }

const SourceInfo& TerrainRaycaster::source(int index) const {
  assert(index >= 0 && index < source_count());
  return impl_->sources[static_cast<std::size_t>(index)]->info;
}

std::vector<terrain::SourceExtent> TerrainRaycaster::Extents() const {
  std::vector<terrain::SourceExtent> extents;
  extents.reserve(impl_->sources.size());
  for (const std::unique_ptr<Source>& s : impl_->sources) extents.push_back(s->info.extent);
  return extents;
}

const RaycasterOptions& TerrainRaycaster::options() const { return impl_->options; }

void TerrainRaycaster::Heights(int source, std::span<const Eigen::Vector2d> xz_source,
                               std::span<double> out_heights, QueryStats* stats,
                               Detail detail) const {
  assert(out_heights.size() == xz_source.size());
  const Source* s = impl_->Queryable(source, xz_source.size(), out_heights.data(), stats);
  if (s == nullptr) return;
  Batch b;
  b.xz = xz_source.data();
  b.n = xz_source.size();
  b.out = out_heights.data();
  b.coarse = detail == Detail::kCoarse;
  impl_->Cast(*s, b, stats);
}

void TerrainRaycaster::HeightsUnderPlacement(const terrain::Placement& placement,
                                             std::span<const Eigen::Vector2d> xz_patch,
                                             std::span<double> out_heights,
                                             QueryStats* stats) const {
  HeightsUnderPlacements(std::span<const terrain::Placement>(&placement, 1), xz_patch, out_heights,
                         stats);
}

void TerrainRaycaster::HeightsUnderPlacements(std::span<const terrain::Placement> placements,
                                              std::span<const Eigen::Vector2d> xz_patch,
                                              std::span<double> out_heights, QueryStats* stats,
                                              Detail detail) const {
  const std::size_t n = xz_patch.size();
  assert(out_heights.size() == placements.size() * n);
  assert(placements.size() * n < (std::size_t{1} << 32) && "batch too large for 32-bit indices");
  if (n == 0 || placements.empty()) return;
  // Group the placements by source (stable), then cast each group as one sorted batch.
  std::vector<std::uint32_t> order(placements.size());
  for (std::size_t p = 0; p < order.size(); ++p) order[p] = static_cast<std::uint32_t>(p);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return placements[a].source < placements[b].source;
  });
  // Cast() uses other members of the scratch than xz and out_index.
  Scratch& sc = ThreadScratch();
  for (std::size_t g = 0; g < order.size();) {
    const int source = placements[order[g]].source;
    std::size_t g_end = g;
    while (g_end < order.size() && placements[order[g_end]].source == source) ++g_end;
    if (source == terrain::kFlatSource) {
      for (std::size_t q = g; q < g_end; ++q) {
        std::fill_n(out_heights.data() + static_cast<std::size_t>(order[q]) * n, n, 0.0);
      }
      g = g_end;
      continue;
    }
    const std::size_t rays = (g_end - g) * n;
    sc.xz.resize(rays);
    sc.out_index.resize(rays);
    for (std::size_t q = g; q < g_end; ++q) {
      const std::size_t p = order[q];
      terrain::SourceFromPatch(placements[p], xz_patch,
                                std::span<Eigen::Vector2d>(sc.xz.data() + (q - g) * n, n));
      for (std::size_t i = 0; i < n; ++i) {
        sc.out_index[(q - g) * n + i] = static_cast<std::uint32_t>(p * n + i);
      }
    }
    const Source* s = impl_->Queryable(source, 0, nullptr, stats);
    if (s != nullptr) {
      Batch b;
      b.xz = sc.xz.data();
      b.n = rays;
      b.out = out_heights.data();
      b.out_index = sc.out_index.data();
      b.coarse = detail == Detail::kCoarse;
      impl_->Cast(*s, b, stats);
    } else {
      for (std::uint32_t o : sc.out_index) out_heights[o] = kNaN;
      if (stats != nullptr) {
        stats->rays += static_cast<std::int64_t>(rays);
        stats->misses += static_cast<std::int64_t>(rays);
      }
    }
    g = g_end;
  }
}

void TerrainRaycaster::UpwardHits(int source, std::span<const Eigen::Vector3d> from_source,
                                  std::span<double> out_heights, QueryStats* stats) const {
  assert(out_heights.size() == from_source.size());
  const Source* s = impl_->Queryable(source, from_source.size(), out_heights.data(), stats);
  if (s == nullptr) return;
  std::vector<Eigen::Vector2d> xz(from_source.size());
  std::vector<double> from_y(from_source.size());
  for (std::size_t i = 0; i < from_source.size(); ++i) {
    xz[i] = Eigen::Vector2d(from_source[i].x(), from_source[i].z());
    from_y[i] = from_source[i].y();
  }
  Batch b;
  b.xz = xz.data();
  b.n = xz.size();
  b.from_y = from_y.data();
  b.out = out_heights.data();
  impl_->Cast(*s, b, stats);
}

}  // namespace mocapforge::terrain
