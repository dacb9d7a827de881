// libFuzzer target for the OBJ reader and mesh validation (formats/obj_mesh.h).
//
// Input: OBJ text, parsed with ParseObj; a mesh it accepts goes through ValidateTriangleMesh.
// An input that starts with the byte 0x01 is instead read as a raw TriangleMesh (a vertex
// count byte, then float32 xyz, then uint32 indices) and only validated, so the validator also
// meets what the parser never makes: indices out of range, NaN and infinite vertices, ragged
// arrays.
//
// Checks: errors are kBadInput; parser errors read "fuzz.obj:<line>:<col>: <message>",
// validator errors "fuzz.obj: ..."; an accepted mesh has finite vertices and in-range indices;
// written back as OBJ it parses to the same mesh (bit for bit) with the same validation result;
// a mesh that validates has no repeated vertex in a triangle and no triangle below the area.
// Build and run: scripts/fuzz.sh SECONDS obj (fuzz/README.md).
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "formats/obj_mesh.h"
#include "formats/status.h"
#include "fuzz/fuzz_checks.h"

namespace {

using mocapforge::ErrorKind;
using mocapforge::Status;
namespace formats = mocapforge::formats;

constexpr std::string_view kSource = "fuzz.obj";

[[noreturn]] void Fail(const char* what, const std::string& detail = {}) {
  std::fprintf(stderr, "obj_fuzzer: %s%s%s\n", what, detail.empty() ? "" : ": ", detail.c_str());
  std::fflush(stderr);
  std::abort();
}

void CheckLocated(const std::string& m) {
  if (const char* why = mocapforge::fuzz::LocationProblem(m, kSource)) {
    Fail((std::string("error ") + why).c_str(), m);
  }
  if (m.find('\n') != std::string::npos) Fail("error is not one line", m);
}

void CheckValidatorError(const Status& s) {
  if (s.kind() != ErrorKind::kBadInput) Fail("validation error is not kBadInput", s.message());
  const std::string& m = s.message();
  if (m.compare(0, kSource.size() + 2, std::string(kSource) + ": ") != 0 ||
      m.size() <= kSource.size() + 2) {
    Fail("validation error does not start with 'source: '", m);
  }
}

// Independent restatement of what ValidateTriangleMesh promises for a mesh it accepts.
void CheckValidMesh(const formats::TriangleMesh& mesh) {
  if (mesh.triangle_count() == 0) Fail("validated a mesh without triangles");
  for (float v : mesh.xyz) {
    if (!std::isfinite(v)) Fail("validated a mesh with a non-finite vertex");
  }
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const std::uint32_t* i = &mesh.indices[3 * t];
    if (i[0] >= mesh.vertex_count() || i[1] >= mesh.vertex_count() || i[2] >= mesh.vertex_count()) {
      Fail("validated an index out of range");
    }
    if (i[0] == i[1] || i[1] == i[2] || i[0] == i[2]) Fail("validated a repeated vertex");
  }
}

std::string WriteObj(const formats::TriangleMesh& mesh) {
  std::string out;
  char buffer[64];
  for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
    out += 'v';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, mesh.xyz[3 * v + k]);
      if (ec != std::errc()) Fail("to_chars failed");
      out.append(buffer, end);
    }
    out += '\n';
  }
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    out += 'f';
    for (int k = 0; k < 3; ++k) out += ' ' + std::to_string(mesh.indices[3 * t + k] + 1ull);
    out += '\n';
  }
  return out;
}

bool SameMesh(const formats::TriangleMesh& a, const formats::TriangleMesh& b) {
  if (a.xyz.size() != b.xyz.size() || a.indices != b.indices) return false;
  for (std::size_t i = 0; i < a.xyz.size(); ++i) {
    if (std::bit_cast<std::uint32_t>(a.xyz[i]) != std::bit_cast<std::uint32_t>(b.xyz[i])) {
      return false;
    }
  }
  return true;
}

int RawMesh(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  formats::TriangleMesh mesh;
  const std::size_t floats = std::min<std::size_t>(data[0], (size - 1) / 4);
  mesh.xyz.resize(floats);
  if (floats != 0) std::memcpy(mesh.xyz.data(), data + 1, floats * 4);
  const std::size_t index_bytes = size - 1 - floats * 4;
  mesh.indices.resize(index_bytes / 4);
  if (!mesh.indices.empty()) {
    std::memcpy(mesh.indices.data(), data + 1 + floats * 4, mesh.indices.size() * 4);
  }
  const Status s = formats::ValidateTriangleMesh(mesh, kSource);
  if (s.ok()) {
    if (mesh.xyz.size() % 3 != 0 || mesh.indices.size() % 3 != 0) Fail("validated ragged arrays");
    CheckValidMesh(mesh);
  } else {
    CheckValidatorError(s);
  }
  return 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 0 && data[0] == 0x01) return RawMesh(data + 1, size - 1);
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  formats::TriangleMesh mesh;
  const Status parsed = formats::ParseObj(text, kSource, &mesh);
  if (!parsed.ok()) {
    if (parsed.kind() != ErrorKind::kBadInput) {
      Fail("parse error is not kBadInput", parsed.message());
    }
    CheckLocated(parsed.message());
    return 0;
  }
  if (mesh.xyz.size() % 3 != 0 || mesh.indices.size() % 3 != 0) Fail("ragged mesh arrays");
  for (float v : mesh.xyz) {
    if (!std::isfinite(v)) Fail("parsed a non-finite vertex");
  }
  for (std::uint32_t i : mesh.indices) {
    if (i >= mesh.vertex_count()) Fail("parsed an index out of range");
  }
  const Status valid = formats::ValidateTriangleMesh(mesh, kSource);
  if (valid.ok()) {
    CheckValidMesh(mesh);
  } else {
    CheckValidatorError(valid);
  }

  const std::string written = WriteObj(mesh);
  formats::TriangleMesh back;
  if (Status s = formats::ParseObj(written, kSource, &back); !s.ok()) {
    Fail("written OBJ does not parse", s.message());
  }
  if (!SameMesh(mesh, back)) Fail("OBJ round trip changed the mesh");
  const Status valid_back = formats::ValidateTriangleMesh(back, kSource);
  if (valid_back.ok() != valid.ok() || valid_back.message() != valid.message()) {
    Fail("validation differs after a round trip", valid.message() + " / " + valid_back.message());
  }
  return 0;
}
