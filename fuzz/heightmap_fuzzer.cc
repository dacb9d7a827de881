// libFuzzer target for the heightmap readers (formats/heightmap.h): text grids, PGM (P2, P5)
// and raw float32. The first byte picks the reader and a few options; the rest is the file:
//
//   byte 0, bits 0-1: 0 text grid, 1 PGM, 2 raw float32 (square grid inferred from the size),
//                     3 raw float32 with an explicit width (byte 1 + 1) and depth (size / width,
//                     + byte 2 % 3 - 1, so the size does not always fit)
//   byte 0, bits 2-3: height scale 1, 0.01, 1e30 (overflows a float), -2.5
//   byte 0, bit 4:    max_samples 2^26 (the default) or 64 (the limit paths)
//
// Checks: an error is kBadInput (or kConfig for a raw width/depth below 2) and reads
// "fuzz.<ext>:<line>:<col>: <message>" with a 1-based position; a success gives a grid of at
// least 2 x 2 finite samples, exactly width * depth of them, within max_samples; bilinear
// lookups stay within the samples' range; WriteTextGrid -> ParseTextGrid gives the same heights.
// Build and run: scripts/fuzz.sh SECONDS heightmap (fuzz/README.md).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "formats/heightmap.h"
#include "formats/status.h"
#include "fuzz/fuzz_checks.h"

namespace {

using mocapforge::ErrorKind;
using mocapforge::Status;
namespace formats = mocapforge::formats;

[[noreturn]] void Fail(const char* what, const std::string& detail = {}) {
  std::fprintf(stderr, "heightmap_fuzzer: %s%s%s\n", what, detail.empty() ? "" : ": ",
               detail.c_str());
  std::fflush(stderr);
  std::abort();
}

// "<source>:<line>:<col>: <message>" with line, col >= 1 and a non-empty message.
void CheckLocated(const std::string& m, std::string_view source) {
  if (const char* why = mocapforge::fuzz::LocationProblem(m, source)) {
    Fail((std::string("error ") + why).c_str(), m);
  }
  if (m.find('\n') != std::string::npos) Fail("error is not one line", m);
}

void CheckHeightmap(const formats::Heightmap& h, const formats::GridOptions& options) {
  if (h.width < 2 || h.depth < 2) Fail("accepted a grid smaller than 2 x 2");
  const std::size_t n = static_cast<std::size_t>(h.width) * static_cast<std::size_t>(h.depth);
  if (h.heights.size() != n) Fail("heights.size() != width * depth");
  if (n > options.max_samples) Fail("more samples than max_samples");
  if (h.cell_m != options.cell_m || h.origin_x != options.origin_x ||
      h.origin_z != options.origin_z) {
    Fail("cell size or origin not taken from the options");
  }
  float lo = h.heights[0], hi = h.heights[0];
  for (float v : h.heights) {
    if (!std::isfinite(v)) Fail("non-finite height");
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  // Bilinear lookups inside, on the edge and outside the grid (clamped).
  const double xs[] = {h.origin_x - 1.0, h.origin_x, h.origin_x + 0.37 * h.cell_m, h.max_x(),
                       h.max_x() + 5.0};
  const double zs[] = {h.origin_z - 3.0, h.origin_z, h.origin_z + 1.5 * h.cell_m, h.max_z(),
                       h.max_z() + 0.5};
  for (double x : xs) {
    for (double z : zs) {
      const double v = h.At(x, z);
      // Interpolating between floats whose difference overflows a float stays finite in double.
      if (!std::isfinite(v)) Fail("Heightmap::At is not finite");
      const double slack =
          1e-9 * std::max(std::fabs(static_cast<double>(lo)), std::fabs(static_cast<double>(hi)));
      if (v < static_cast<double>(lo) - slack || v > static_cast<double>(hi) + slack) {
        Fail("Heightmap::At outside the range of the samples");
      }
    }
  }
  // The writer round-trips exactly (compared with ==: -0 and +0 are the same height).
  const std::string text = formats::WriteTextGrid(h);
  formats::GridOptions plain;
  plain.cell_m = options.cell_m;
  plain.max_samples = options.max_samples;
  formats::Heightmap back;
  if (Status s = formats::ParseTextGrid(text, "fuzz.written.txt", plain, &back); !s.ok()) {
    Fail("WriteTextGrid output does not parse", s.message());
  }
  if (back.width != h.width || back.depth != h.depth) Fail("round trip changed the size");
  for (std::size_t i = 0; i < n; ++i) {
    if (!(back.heights[i] == h.heights[i])) {
      Fail("round trip changed a height", "sample " + std::to_string(i));
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const unsigned mode = data[0];
  const std::string_view bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  formats::GridOptions options;
  options.cell_m = 0.25;
  options.origin_x = -3.0;
  options.origin_z = 7.5;
  options.height_offset_m = 0.5;
  static constexpr double kScales[4] = {1.0, 0.01, 1e30, -2.5};
  options.height_scale = kScales[(mode >> 2) & 3];
  if ((mode >> 4) & 1) options.max_samples = 64;

  formats::Heightmap h;
  Status status;
  std::string_view source;
  switch (mode & 3) {
    case 0:
      source = "fuzz.txt";
      status = formats::ParseTextGrid(bytes, source, options, &h);
      break;
    case 1:
      source = "fuzz.pgm";
      status = formats::ParsePgm(bytes, source, options, &h);
      break;
    case 2:
      source = "fuzz.f32";
      status = formats::ParseRawFloat32(bytes, source, 0, 0, options, &h);
      break;
    default: {
      // Width and depth from the next two bytes; the grid is what follows them.
      if (bytes.size() < 2) return 0;
      const int width = static_cast<unsigned char>(bytes[0]) + 1;
      const std::string_view grid = bytes.substr(2);
      const int depth = static_cast<int>(grid.size() / 4 / static_cast<std::size_t>(width)) +
                        static_cast<unsigned char>(bytes[1]) % 3 - 1;
      source = "fuzz.raw";
      status = formats::ParseRawFloat32(grid, source, width, depth, options, &h);
      // A width or depth below 2 is the caller's mistake (kConfig, no position), unless the
      // bytes are already wrong (a located kBadInput, checked below).
      if (!status.ok() && status.kind() == ErrorKind::kConfig) {
        if (width >= 2 && depth >= 2) {
          Fail("kConfig error for a usable width and depth", status.message());
        }
        if (status.message().compare(0, source.size() + 2, std::string(source) + ": ") != 0) {
          Fail("kConfig error does not name the source", status.message());
        }
        return 0;
      }
      break;
    }
  }
  if (!status.ok()) {
    if (status.kind() != ErrorKind::kBadInput) {
      Fail("parse error is not kBadInput", status.message());
    }
    CheckLocated(status.message(), source);
    return 0;
  }
  CheckHeightmap(h, options);
  return 0;
}
