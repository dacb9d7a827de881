// Wavefront OBJ reader and triangle mesh validation (formats/obj_mesh.h). One pass over the
// text, line by line, numbers with std::from_chars; the vertex and triangle counts are
// bounded by ObjLimits (and by the text: every vertex and face takes bytes).
#include "formats/obj_mesh.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "formats/file_io.h"
#include "formats/text_scan.h"

namespace mocapforge::formats {
namespace {

std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", v);
  return buffer;
}

// Magnitudes below this round to a finite float (the midpoint between FLT_MAX and 2^128 rounds
// to infinity). Comparing with FLT_MAX rejected "3.4028235e+38", the shortest text of FLT_MAX
// (what std::to_chars writes for it), so a mesh written that way could not be read back.
constexpr double kFloatRoundLimit = 0x1.ffffffp+127;

class ObjParser {
 public:
  ObjParser(std::string_view text, std::string_view source, TriangleMesh* out,
            const ObjLimits& limits)
      : p_(SkipUtf8Bom(text.data(), text.data() + text.size())),
        end_(text.data() + text.size()),
        source_(source),
        out_(out),
        limits_(limits) {}

  Status Run() {
    out_->xyz.clear();
    out_->indices.clear();
    line_start_ = p_;
    while (p_ != end_) {
      SkipHorizontal();
      const char* keyword = p_;
      while (p_ != end_ && !IsSpace(*p_)) ++p_;
      const std::string_view key(keyword, static_cast<std::size_t>(p_ - keyword));
      Status s;
      if (key == "v") {
        s = Vertex(keyword);
      } else if (key == "f") {
        s = Face(keyword);
      }
      // Anything else (empty lines, comments, vt, vn, o, g, s, usemtl, ...) is skipped.
      if (!s.ok()) return s;
      while (p_ != end_ && !IsLineEnd(*p_)) ++p_;
      if (p_ != end_) NextLine();
    }
    return Status::Ok();
  }

 private:
  void SkipHorizontal() {
    while (p_ != end_ && IsHorizontalSpace(*p_)) ++p_;
  }
  void NextLine() {
    if (*p_ == '\r' && p_ + 1 != end_ && p_[1] == '\n') ++p_;
    ++p_;
    ++line_;
    line_start_ = p_;
  }
  bool AtLineEnd() const { return p_ == end_ || IsLineEnd(*p_) || *p_ == '#'; }
  std::string_view TokenAt(const char* at) const {
    const char* e = at;
    while (e != end_ && !IsSpace(*e)) ++e;
    return std::string_view(at, static_cast<std::size_t>(e - at));
  }
  Status ErrorAt(const char* where, const std::string& message) const {
    return Status::At(ErrorKind::kBadInput, source_, line_,
                      static_cast<std::size_t>(where - line_start_) + 1, message);
  }

  Status Vertex(const char* keyword) {
    if (out_->vertex_count() >= limits_.max_vertices) {
      return ErrorAt(keyword, "more than " + std::to_string(limits_.max_vertices) +
                                  " vertices (ObjLimits::max_vertices)");
    }
    static constexpr const char* kAxis[3] = {"x", "y", "z"};
    float v[3];
    for (int k = 0; k < 3; ++k) {
      SkipHorizontal();
      if (AtLineEnd()) {
        return ErrorAt(p_, std::string("expected the vertex's ") + kAxis[k] +
                               " coordinate, found the end of the line");
      }
      const char* token = p_;
      const std::string_view text = TokenAt(token);
      const char* number = token;
      const char* token_end = token + text.size();
      if (*number == '+') ++number;
      double value = 0.0;
      const auto [ptr, ec] = std::from_chars(number, token_end, value);
      if (number == token_end || (number != token && (*number == '+' || *number == '-')) ||
          (ec != std::errc() && ec != std::errc::result_out_of_range) || ptr != token_end) {
        return ErrorAt(token, std::string("expected the vertex's ") + kAxis[k] +
                                  " coordinate, found " + QuoteToken(text));
      }
      if (ec == std::errc::result_out_of_range || !std::isfinite(value) ||
          std::fabs(value) >= kFloatRoundLimit) {
        return ErrorAt(token, std::string("expected a finite ") + kAxis[k] + " coordinate, found " +
                                  QuoteToken(text));
      }
      v[k] = static_cast<float>(value);
      p_ = token_end;
    }
    out_->xyz.insert(out_->xyz.end(), v, v + 3);
    return Status::Ok();
  }

  // One vertex reference "i", "i/t", "i//n" or "i/t/n": resolves i; t and n are skipped.
  Status Reference(std::uint32_t* index) {
    const char* token = p_;
    const std::string_view text = TokenAt(token);
    const char* token_end = token + text.size();
    const char* slash = static_cast<const char*>(std::memchr(token, '/', text.size()));
    const char* index_end = slash != nullptr ? slash : token_end;
    long long value = 0;
    const auto [ptr, ec] = std::from_chars(token, index_end, value);
    if (ec != std::errc() || ptr != index_end) {
      return ErrorAt(token,
                     "expected a vertex index (i, i/t, i//n or i/t/n), found " + QuoteToken(text));
    }
    const long long count = static_cast<long long>(out_->vertex_count());
    if (value == 0) return ErrorAt(token, "vertex index 0 is invalid: OBJ indices start at 1");
    const long long resolved = value > 0 ? value - 1 : count + value;
    if (resolved < 0 || resolved >= count) {
      return ErrorAt(token, "vertex index " + std::to_string(value) +
                                " refers to no vertex defined above (" + std::to_string(count) +
                                " so far)");
    }
    // The texture and normal parts must be integers or empty; their values are not used.
    for (const char* q = index_end; q != token_end; ++q) {
      if (*q != '/' && *q != '-' && !std::isdigit(static_cast<unsigned char>(*q))) {
        return ErrorAt(token,
                       "expected a vertex reference (i, i/t, i//n or i/t/n), found " + QuoteToken(text));
      }
    }
    *index = static_cast<std::uint32_t>(resolved);
    p_ = token_end;
    return Status::Ok();
  }

  Status Face(const char* keyword) {
    std::uint32_t first = 0, previous = 0;
    int n = 0;
    for (;;) {
      SkipHorizontal();
      if (AtLineEnd()) break;
      std::uint32_t index = 0;
      if (Status s = Reference(&index); !s.ok()) return s;
      if (n == 0) {
        first = index;
      } else if (n >= 2) {
        if (out_->triangle_count() >= limits_.max_triangles) {
          return ErrorAt(keyword, "more than " + std::to_string(limits_.max_triangles) +
                                      " triangles (ObjLimits::max_triangles)");
        }
        out_->indices.push_back(first);
        out_->indices.push_back(previous);
        out_->indices.push_back(index);
      }
      previous = index;
      ++n;
    }
    if (n < 3) {
      return ErrorAt(p_, "expected at least 3 vertices in a face, found " + std::to_string(n));
    }
    return Status::Ok();
  }

  const char* p_;
  const char* end_;
  const char* line_start_ = nullptr;
  std::size_t line_ = 1;
  std::string_view source_;
  TriangleMesh* out_;
  const ObjLimits& limits_;
};

}  // namespace

Status ParseObj(std::string_view text, std::string_view source, TriangleMesh* out,
                const ObjLimits& limits) {
  return ObjParser(text, source, out, limits).Run();
}

Status LoadObjFile(const std::string& path, TriangleMesh* out, const ObjLimits& limits) {
  std::string text;
  if (Status s = ReadFileInto(path, &text); !s.ok()) return s;
  return ParseObj(text, path, out, limits);
}

Status ValidateTriangleMesh(const TriangleMesh& mesh, std::string_view source, double min_area) {
  const std::string where(source);
  if (mesh.xyz.size() % 3 != 0 || mesh.indices.size() % 3 != 0) {
    return Status::Error(ErrorKind::kBadInput, where +
                                                   ": mesh arrays are not multiples of 3 (xyz " +
                                                   std::to_string(mesh.xyz.size()) + ", indices " +
                                                   std::to_string(mesh.indices.size()) + ")");
  }
  if (mesh.triangle_count() == 0) {
    return Status::Error(ErrorKind::kBadInput, where + ": mesh has no triangles");
  }
  const std::size_t vertices = mesh.vertex_count();
  for (std::size_t v = 0; v < vertices; ++v) {
    const float* p = &mesh.xyz[3 * v];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      // Name the first triangle that uses it when there is one: that is what Embree would drop.
      std::string user;
      for (std::size_t i = 0; i < mesh.indices.size(); ++i) {
        if (mesh.indices[i] == v) {
          user = ", used by triangle " + std::to_string(i / 3);
          break;
        }
      }
      return Status::Error(ErrorKind::kBadInput, where + ": vertex " + std::to_string(v) +
                                                     " is not finite (NaN or Inf)" + user);
    }
  }
  for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
    const std::uint32_t* i = &mesh.indices[3 * t];
    const std::string name = where + ": triangle " + std::to_string(t) + " (vertices " +
                             std::to_string(i[0]) + ", " + std::to_string(i[1]) + ", " +
                             std::to_string(i[2]) + ")";
    if (i[0] >= vertices || i[1] >= vertices || i[2] >= vertices) {
      return Status::Error(ErrorKind::kBadInput, name + " refers to a vertex out of range (" +
                                                     std::to_string(vertices) + " vertices)");
    }
    if (i[0] == i[1] || i[1] == i[2] || i[0] == i[2]) {
      return Status::Error(ErrorKind::kBadInput, name + " is degenerate: a repeated vertex");
    }
    double e1[3], e2[3];
    for (int k = 0; k < 3; ++k) {
      const double o = mesh.xyz[3 * i[0] + k];
      e1[k] = static_cast<double>(mesh.xyz[3 * i[1] + k]) - o;
      e2[k] = static_cast<double>(mesh.xyz[3 * i[2] + k]) - o;
    }
    const double cx = e1[1] * e2[2] - e1[2] * e2[1];
    const double cy = e1[2] * e2[0] - e1[0] * e2[2];
    const double cz = e1[0] * e2[1] - e1[1] * e2[0];
    const double area = 0.5 * std::sqrt(cx * cx + cy * cy + cz * cz);
    if (!(area >= min_area)) {
      return Status::Error(ErrorKind::kBadInput, name + " is degenerate: area " + Number(area) +
                                                     " is below " + Number(min_area));
    }
  }
  return Status::Ok();
}

}  // namespace mocapforge::formats
