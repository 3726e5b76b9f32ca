/// \file io_mesh_formats.cpp
/// Hand-written readers for OFF, OBJ and STL meshes (writers use CGAL, see core/io_cgal.cpp).
///
/// Why not CGAL's readers (CGAL 5.5 IO::read_OFF / read_OBJ / read_STL): they return only `bool`
/// and print the reason to std::cerr when `verbose` is set, so they cannot produce the errors this
/// project requires (file shorter than its header says, which face index is out of range, NaN/Inf
/// coordinates, a binary STL whose size does not match its triangle count). Besides:
/// read_OBJ's index check lets index #V+1 through (it tests `maxi > size`), and read_STL does not
/// check a binary file's size. These readers are line-based and report the line number.

#include "core/io_internal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>
#include <vector>

namespace rfeps::io_internal {

namespace {

using Tri = std::array<int, 3>;

TriangleMesh make_mesh(std::vector<std::array<double, 3>>&& V, std::vector<Tri>&& F) {
  TriangleMesh m;
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i)
    for (int c = 0; c < 3; ++c) m.V(static_cast<Eigen::Index>(i), c) = V[i][static_cast<std::size_t>(c)];
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i)
    for (int c = 0; c < 3; ++c) m.F(static_cast<Eigen::Index>(i), c) = F[i][static_cast<std::size_t>(c)];
  return m;
}

/// Reads 3 coordinates from `tk`; fails naming `line` and `what`.
std::array<double, 3> read_xyz(const std::string& path, Tokens& tk, std::size_t line, const char* what) {
  std::array<double, 3> p{};
  std::string_view tok;
  for (int c = 0; c < 3; ++c) {
    if (!tk.next(tok)) fail(path, at_line(line) + what + " has fewer than 3 coordinates");
    if (!parse_double(tok, p[static_cast<std::size_t>(c)]))
      fail(path, at_line(line) + "'" + std::string(tok) + "' is not a number (" + what + ")");
  }
  if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
    fail(path, at_line(line) + what + " has a NaN or Inf coordinate");
  return p;
}

void fan(std::vector<Tri>& F, const std::vector<int>& poly) {
  for (std::size_t k = 1; k + 1 < poly.size(); ++k) F.push_back({poly[0], poly[k], poly[k + 1]});
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// OFF: "OFF" (or COFF/NOFF/CNOFF: extra per-vertex values are ignored), then "#V #F [#E]", then
// one vertex per line, then "n i1 ... in [colour]" per face. '#' starts a comment.

TriangleMesh read_off(const std::string& path, const std::string& data) {
  LineReader lines(data);
  std::string_view raw, line;
  const auto next_content = [&]() {
    while (lines.next(raw)) {
      line = strip_comment(raw);
      if (!line.empty()) return true;
    }
    return false;
  };
  if (!next_content()) fail(path, "file contains only comments or blank lines");
  Tokens tk(line);
  std::string_view kw;
  tk.next(kw);
  if (kw != "OFF" && kw != "COFF" && kw != "NOFF" && kw != "CNOFF" && kw != "NCOFF")
    fail(path, at_line(lines.line_number()) + "not an OFF file (unsupported header '" + std::string(kw) + "')");
  std::string_view tok;
  std::array<long long, 3> counts{-1, -1, 0};
  int got = 0;
  // The counts may follow the keyword on the same line.
  while (got < 3 && tk.next(tok)) {
    if (tok == "BINARY") fail(path, "binary OFF is not supported");
    if (!parse_int(tok, counts[static_cast<std::size_t>(got)]))
      fail(path, at_line(lines.line_number()) + "unreadable OFF header: '" + std::string(tok) + "' is not a count");
    ++got;
  }
  if (got == 0) {
    if (!next_content()) fail(path, "unreadable OFF header: no vertex/face counts");
    Tokens t2(line);
    while (got < 3 && t2.next(tok)) {
      if (!parse_int(tok, counts[static_cast<std::size_t>(got)]))
        fail(path, at_line(lines.line_number()) + "unreadable OFF header: '" + std::string(tok) + "' is not a count");
      ++got;
    }
  }
  if (got < 2 || counts[0] < 0 || counts[1] < 0)
    fail(path, "unreadable OFF header: expected '#vertices #faces [#edges]'");
  const auto nv = static_cast<std::size_t>(counts[0]);
  const auto nf = static_cast<std::size_t>(counts[1]);
  if (nv > static_cast<std::size_t>(std::numeric_limits<int>::max())) fail(path, "OFF vertex count too large");
  if (nf == 0) fail(path, "OFF file has no faces: it is a point set, not a mesh");

  std::vector<std::array<double, 3>> V;
  V.reserve(std::min(nv, data.size() / 6));  // a vertex line has at least 6 bytes
  for (std::size_t i = 0; i < nv; ++i) {
    if (!next_content())
      fail(path, "file ends after " + std::to_string(i) + " of " + std::to_string(nv) +
                     " vertices (file shorter than its header says)");
    Tokens t(line);
    V.push_back(read_xyz(path, t, lines.line_number(), ("vertex " + std::to_string(i)).c_str()));
  }
  std::vector<Tri> F;
  F.reserve(std::min(nf, data.size() / 8));
  std::vector<int> poly;
  for (std::size_t f = 0; f < nf; ++f) {
    if (!next_content())
      fail(path, "file ends after " + std::to_string(f) + " of " + std::to_string(nf) +
                     " faces (file shorter than its header says)");
    const std::size_t ln = lines.line_number();
    Tokens t(line);
    long long n = 0;
    if (!t.next(tok) || !parse_int(tok, n)) fail(path, at_line(ln) + "face " + std::to_string(f) + ": bad vertex count");
    if (n < 3) fail(path, at_line(ln) + "face " + std::to_string(f) + " has " + std::to_string(n) + " vertices (at least 3 needed)");
    poly.clear();
    for (long long k = 0; k < n; ++k) {
      long long v = 0;
      if (!t.next(tok)) fail(path, at_line(ln) + "face " + std::to_string(f) + " lists fewer than " + std::to_string(n) + " vertex indices");
      if (!parse_int(tok, v)) fail(path, at_line(ln) + "face " + std::to_string(f) + ": '" + std::string(tok) + "' is not a vertex index");
      if (v < 0 || v >= static_cast<long long>(nv))
        fail(path, at_line(ln) + "face " + std::to_string(f) + " has vertex index " + std::to_string(v) +
                       " out of range [0, " + std::to_string(nv) + ")");
      poly.push_back(static_cast<int>(v));
    }
    fan(F, poly);
  }
  return make_mesh(std::move(V), std::move(F));
}

// ---------------------------------------------------------------------------------------------
// OBJ: "v x y z [w | r g b]" and "f a b c ..." with a = i, i/t, i//n or i/t/n (1-based, negative =
// relative to the vertices read so far). Polygons are fan-triangulated; other statements ignored.

TriangleMesh read_obj(const std::string& path, const std::string& data) {
  LineReader lines(data);
  std::string_view raw;
  std::vector<std::array<double, 3>> V;
  std::vector<Tri> F;
  std::vector<int> poly;
  long long max_index = 0;  // largest 1-based positive index, checked once all vertices are known
  std::size_t max_line = 0;
  while (lines.next(raw)) {
    const std::string_view line = strip_comment(raw);
    if (line.empty()) continue;
    const std::size_t ln = lines.line_number();
    Tokens tk(line);
    std::string_view kw, tok;
    tk.next(kw);
    if (kw == "v") {
      V.push_back(read_xyz(path, tk, ln, "vertex"));
    } else if (kw == "f") {
      poly.clear();
      while (tk.next(tok)) {
        const std::string_view idx = tok.substr(0, tok.find('/'));
        long long v = 0;
        if (!parse_int(idx, v)) fail(path, at_line(ln) + "'" + std::string(tok) + "' is not a vertex index");
        if (v == 0) fail(path, at_line(ln) + "vertex index 0 (OBJ indices start at 1)");
        if (v < 0) {
          const long long r = static_cast<long long>(V.size()) + v;
          if (r < 0)
            fail(path, at_line(ln) + "relative vertex index " + std::to_string(v) + " out of range (only " +
                           std::to_string(V.size()) + " vertices before this face)");
          v = r;
        } else {
          if (v > max_index) {
            max_index = v;
            max_line = ln;
          }
          if (v > std::numeric_limits<int>::max()) fail(path, at_line(ln) + "vertex index too large");
          v -= 1;
        }
        poly.push_back(static_cast<int>(v));
      }
      if (poly.size() < 3)
        fail(path, at_line(ln) + "face has " + std::to_string(poly.size()) + " vertices (at least 3 needed)");
      fan(F, poly);
    }
  }
  if (max_index > static_cast<long long>(V.size()))
    fail(path, at_line(max_line) + "face has vertex index " + std::to_string(max_index) + " out of range 1.." +
                   std::to_string(V.size()));
  if (F.empty())
    fail(path, V.empty() ? std::string("OBJ file has no vertices and no faces")
                         : "OBJ file has no faces ('f' lines): not a mesh");
  return make_mesh(std::move(V), std::move(F));
}

// ---------------------------------------------------------------------------------------------
// STL. Binary: 80-byte header, uint32 triangle count n, then n records of 50 bytes (normal,
// 3 vertices as float32 little-endian, uint16 attribute); the file size must be 84 + 50 n.
// ASCII: "solid", then "facet normal ... outer loop vertex x y z (x3) endloop endfacet", "endsolid".
// STL stores each triangle's corners separately; exactly equal positions are merged so the mesh is
// indexed (-0 and +0 are the same position). Vertices are numbered in order of first appearance.

namespace {

struct KeyHash {
  std::size_t operator()(const std::array<std::uint64_t, 3>& k) const {
    std::uint64_t h = k[0] * 0x9E3779B97F4A7C15ull;
    h ^= k[1] + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    h ^= k[2] + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

class VertexMerger {
 public:
  explicit VertexMerger(std::size_t expected) { map_.reserve(expected); }
  int add(std::array<double, 3> p) {
    std::array<std::uint64_t, 3> k{};
    for (std::size_t c = 0; c < 3; ++c) {
      p[c] += 0.0;  // -0 -> +0
      std::memcpy(&k[c], &p[c], sizeof(double));
    }
    const auto [it, inserted] = map_.try_emplace(k, static_cast<int>(V.size()));
    if (inserted) V.push_back(p);
    return it->second;
  }
  std::vector<std::array<double, 3>> V;

 private:
  std::unordered_map<std::array<std::uint64_t, 3>, int, KeyHash> map_;
};

bool starts_with_solid(const std::string& data) {
  std::size_t i = 0;
  while (i < data.size() && Tokens::is_space(data[i])) ++i;
  return data.compare(i, 5, "solid") == 0;
}

TriangleMesh read_stl_binary(const std::string& path, const std::string& data, std::uint32_t n) {
  VertexMerger merge(static_cast<std::size_t>(n) / 2 + 16);
  std::vector<Tri> F;
  F.reserve(n);
  const char* p = data.data() + 84;
  for (std::uint32_t t = 0; t < n; ++t, p += 50) {
    Tri tri{};
    for (int c = 0; c < 3; ++c) {
      float xyz[3];
      std::memcpy(xyz, p + 12 + 12 * c, 12);  // STL is little-endian; so is every supported host
      const std::array<double, 3> q{xyz[0], xyz[1], xyz[2]};
      if (!std::isfinite(q[0]) || !std::isfinite(q[1]) || !std::isfinite(q[2]))
        fail(path, "triangle " + std::to_string(t) + " has a NaN or Inf coordinate");
      tri[static_cast<std::size_t>(c)] = merge.add(q);
    }
    F.push_back(tri);
  }
  return make_mesh(std::move(merge.V), std::move(F));
}

TriangleMesh read_stl_ascii(const std::string& path, const std::string& data) {
  LineReader lines(data);
  std::string_view line;
  VertexMerger merge(data.size() / 200 + 16);
  std::vector<Tri> F;
  Tri tri{};
  int corners = -1;  // -1: outside a facet
  while (lines.next(line)) {
    const std::size_t ln = lines.line_number();
    Tokens tk(line);
    std::string_view kw;
    if (!tk.next(kw)) continue;
    if (kw == "vertex") {
      if (corners < 0) fail(path, at_line(ln) + "'vertex' outside a facet");
      if (corners == 3) fail(path, at_line(ln) + "facet has more than 3 vertices");
      tri[static_cast<std::size_t>(corners++)] = merge.add(read_xyz(path, tk, ln, "vertex"));
    } else if (kw == "facet") {
      if (corners >= 0) fail(path, at_line(ln) + "'facet' inside a facet (missing 'endfacet')");
      corners = 0;
    } else if (kw == "endfacet") {
      if (corners != 3)
        fail(path, at_line(ln) + "facet has " + std::to_string(std::max(corners, 0)) + " vertices, expected 3");
      F.push_back(tri);
      corners = -1;
    } else if (kw == "solid" || kw == "endsolid" || kw == "outer" || kw == "endloop") {
      // structure only
    } else {
      fail(path, at_line(ln) + "unexpected keyword '" + std::string(kw) + "' in ASCII STL");
    }
  }
  if (corners >= 0) fail(path, "file ends inside a facet (after " + std::to_string(F.size()) + " complete facets)");
  if (F.empty()) fail(path, "ASCII STL file has no facets");
  return make_mesh(std::move(merge.V), std::move(F));
}

}  // namespace

TriangleMesh read_stl(const std::string& path, const std::string& data) {
  const std::size_t size = data.size();
  std::uint32_t n = 0;
  if (size >= 84) std::memcpy(&n, data.data() + 80, 4);
  const std::uint64_t expected = 84 + 50ull * n;
  const bool binary_size_ok = size >= 84 && expected == size;
  // Binary files may begin with "solid" too; a size consistent with the count decides.
  if (binary_size_ok) {
    if (n == 0) fail(path, "binary STL file has no triangles");
    return read_stl_binary(path, data, n);
  }
  // ASCII unless the bytes say otherwise: binary STL headers may also begin with "solid", but a
  // binary file practically always holds NUL bytes (count, attribute words), text never does.
  const bool has_nul = data.find('\0') != std::string::npos;
  if (starts_with_solid(data) && !has_nul) return read_stl_ascii(path, data);
  const std::string not_ascii = starts_with_solid(data) ? "" : "; it does not begin with 'solid', so it is not ASCII STL";
  if (size < 84)
    fail(path, "too short for a binary STL (" + std::to_string(size) + " bytes, header needs 84)" + not_ascii);
  fail(path, "binary STL size " + std::to_string(size) + " bytes does not match its triangle count " +
                 std::to_string(n) + " (expected 84 + 50 * " + std::to_string(n) + " = " + std::to_string(expected) +
                 " bytes)" + not_ascii);
}

}  // namespace rfeps::io_internal
