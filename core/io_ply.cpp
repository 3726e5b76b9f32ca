/// \file io_ply.cpp
/// Hand-written PLY reader (ASCII, binary little- and big-endian; point clouds and meshes) and
/// point-cloud writer.
///
/// Why not CGAL's PLY I/O (CGAL 5.5, CGAL/IO/PLY.h, read_ply_points.h, write_ply_points.h):
/// - its readers return only `bool`; the reason (missing element, file shorter than the header
///   says, bad list count, ...) is printed to std::cerr when `verbose` is set, so we could not
///   raise an exception that names the problem, and library code must not print;
/// - reading optional properties (normals, `label`) needs the header to be inspected before the
///   typed read call, i.e. a second parser of our own anyway;
/// - write_PLY_with_properties() asserts on an empty range and prints to std::cerr.
/// Mesh PLY files are *written* with CGAL (core/io_cgal.cpp); this file reads both.
///
/// Speed: binary bodies are decoded straight from the in-memory file (one memcpy per value, one
/// bounds check per record); ASCII numbers use std::from_chars / std::to_chars (shortest exact
/// round trip).

#include "core/atomic_file.h"
#include "core/io_internal.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <ostream>
#include <vector>

namespace rfeps::io_internal {

namespace {

enum class PType { I8, U8, I16, U16, I32, U32, F32, F64 };

bool ptype_from_name(std::string_view s, PType& t) {
  if (s == "char" || s == "int8") t = PType::I8;
  else if (s == "uchar" || s == "uint8") t = PType::U8;
  else if (s == "short" || s == "int16") t = PType::I16;
  else if (s == "ushort" || s == "uint16") t = PType::U16;
  else if (s == "int" || s == "int32") t = PType::I32;
  else if (s == "uint" || s == "uint32") t = PType::U32;
  else if (s == "float" || s == "float32") t = PType::F32;
  else if (s == "double" || s == "float64") t = PType::F64;
  else return false;
  return true;
}

std::size_t ptype_size(PType t) {
  switch (t) {
    case PType::I8: case PType::U8: return 1;
    case PType::I16: case PType::U16: return 2;
    case PType::I32: case PType::U32: case PType::F32: return 4;
    case PType::F64: return 8;
  }
  return 0;
}

bool ptype_is_integer(PType t) { return t != PType::F32 && t != PType::F64; }

struct Property {
  std::string name;
  PType type = PType::F32;   // value type (item type for lists)
  bool is_list = false;
  PType count_type = PType::U8;
};

struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Property> props;
  int find(std::string_view n) const {
    for (std::size_t i = 0; i < props.size(); ++i)
      if (props[i].name == n) return static_cast<int>(i);
    return -1;
  }
  bool has_list() const {
    for (const auto& p : props)
      if (p.is_list) return true;
    return false;
  }
};

enum class Format { Ascii, BinaryLE, BinaryBE };

struct Header {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  std::size_t body_offset = 0;  // byte offset of the first body byte
  std::size_t body_line = 0;    // line number of the last header line (ASCII bodies count on)
};

Header parse_header(const std::string& path, const std::string& data) {
  Header h;
  LineReader lines(data);
  std::string_view line;
  if (!lines.next(line) || strip_comment(line) != "ply")
    fail(path, "not a PLY file (first line is not 'ply')");
  bool have_format = false;
  while (true) {
    if (!lines.next(line)) fail(path, "unreadable PLY header: no 'end_header' line");
    const std::size_t ln = lines.line_number();
    Tokens tk(line);
    std::string_view kw;
    if (!tk.next(kw)) continue;
    if (kw == "comment" || kw == "obj_info") continue;
    if (kw == "end_header") {
      h.body_offset = lines.offset();
      h.body_line = ln;
      break;
    }
    if (kw == "format") {
      std::string_view f, v;
      if (!tk.next(f) || !tk.next(v)) fail(path, at_line(ln) + "unreadable PLY header: incomplete 'format' line");
      if (f == "ascii") h.format = Format::Ascii;
      else if (f == "binary_little_endian") h.format = Format::BinaryLE;
      else if (f == "binary_big_endian") h.format = Format::BinaryBE;
      else fail(path, at_line(ln) + "unsupported PLY format '" + std::string(f) + "'");
      if (v != "1.0") fail(path, at_line(ln) + "unsupported PLY version '" + std::string(v) + "'");
      have_format = true;
    } else if (kw == "element") {
      std::string_view name, cnt;
      long long n = 0;
      if (!tk.next(name) || !tk.next(cnt) || !parse_int(cnt, n) || n < 0)
        fail(path, at_line(ln) + "unreadable PLY header: bad 'element' line '" + std::string(line) + "'");
      h.elements.push_back({std::string(name), static_cast<std::size_t>(n), {}});
    } else if (kw == "property") {
      if (h.elements.empty()) fail(path, at_line(ln) + "unreadable PLY header: 'property' before any 'element'");
      Property p;
      std::string_view t;
      if (!tk.next(t)) fail(path, at_line(ln) + "unreadable PLY header: empty 'property' line");
      if (t == "list") {
        std::string_view ct, it;
        if (!tk.next(ct) || !tk.next(it)) fail(path, at_line(ln) + "unreadable PLY header: incomplete list property");
        if (!ptype_from_name(ct, p.count_type) || !ptype_is_integer(p.count_type))
          fail(path, at_line(ln) + "unsupported PLY list count type '" + std::string(ct) + "'");
        if (!ptype_from_name(it, p.type)) fail(path, at_line(ln) + "unknown PLY property type '" + std::string(it) + "'");
        p.is_list = true;
      } else if (!ptype_from_name(t, p.type)) {
        fail(path, at_line(ln) + "unknown PLY property type '" + std::string(t) + "'");
      }
      std::string_view name;
      if (!tk.next(name)) fail(path, at_line(ln) + "unreadable PLY header: property without a name");
      p.name = std::string(name);
      h.elements.back().props.push_back(std::move(p));
    } else {
      fail(path, at_line(ln) + "unreadable PLY header: unknown keyword '" + std::string(kw) + "'");
    }
  }
  if (!have_format) fail(path, "unreadable PLY header: no 'format' line");
  return h;
}

constexpr bool host_is_little_endian() {
#if defined(__BYTE_ORDER__) && (__BYTE_ORDER__ == __ORDER_BIG_ENDIAN__)
  return false;
#else
  return true;
#endif
}

template <typename T>
T load(const char* p, bool swap) {
  T v;
  if (!swap) {
    std::memcpy(&v, p, sizeof(T));
  } else {
    char b[sizeof(T)];
    for (std::size_t i = 0; i < sizeof(T); ++i) b[i] = p[sizeof(T) - 1 - i];
    std::memcpy(&v, b, sizeof(T));
  }
  return v;
}

double load_as_double(const char* p, PType t, bool swap) {
  switch (t) {
    case PType::I8: return load<std::int8_t>(p, swap);
    case PType::U8: return load<std::uint8_t>(p, swap);
    case PType::I16: return load<std::int16_t>(p, swap);
    case PType::U16: return load<std::uint16_t>(p, swap);
    case PType::I32: return load<std::int32_t>(p, swap);
    case PType::U32: return load<std::uint32_t>(p, swap);
    case PType::F32: return load<float>(p, swap);
    case PType::F64: return load<double>(p, swap);
  }
  return 0;
}

/// What the caller wants from the body.
struct Wanted {
  bool normals = false;
  bool labels = false;
  bool faces = false;
};

/// Decoded body.
struct Body {
  Points P, N;
  std::vector<std::uint8_t> labels;
  std::vector<std::array<int, 3>> tris;
};

/// Column roles of the vertex element.
struct VertexLayout {
  int x = -1, y = -1, z = -1, nx = -1, ny = -1, nz = -1, label = -1;
};

VertexLayout vertex_layout(const std::string& path, const Element& e, const Wanted& w) {
  VertexLayout L;
  L.x = e.find("x");
  L.y = e.find("y");
  L.z = e.find("z");
  if (L.x < 0 || L.y < 0 || L.z < 0) fail(path, "PLY 'vertex' element lacks one of the properties x, y, z");
  if (w.normals) {
    L.nx = e.find("nx");
    L.ny = e.find("ny");
    L.nz = e.find("nz");
    const int found = (L.nx >= 0) + (L.ny >= 0) + (L.nz >= 0);
    if (found != 0 && found != 3) fail(path, "PLY 'vertex' element has only some of the properties nx, ny, nz");
  }
  if (w.labels) L.label = e.find("label");
  for (int i : {L.x, L.y, L.z, L.nx, L.ny, L.nz, L.label})
    if (i >= 0 && e.props[static_cast<std::size_t>(i)].is_list)
      fail(path, "PLY vertex property '" + e.props[static_cast<std::size_t>(i)].name + "' is a list, expected a scalar");
  return L;
}

int face_list_index(const std::string& path, const Element& e) {
  int i = e.find("vertex_indices");
  if (i < 0) i = e.find("vertex_index");
  if (i < 0 || !e.props[static_cast<std::size_t>(i)].is_list)
    fail(path, "PLY 'face' element has no list property 'vertex_indices'");
  if (!ptype_is_integer(e.props[static_cast<std::size_t>(i)].type))
    fail(path, "PLY face property 'vertex_indices' has a non-integer item type");
  return i;
}

std::string short_of(const std::string& elem, std::size_t got, std::size_t want) {
  return "file ends after " + std::to_string(got) + " of " + std::to_string(want) + " '" + elem +
         "' elements (file shorter than its header says)";
}

void set_label(const std::string& path, Body& b, std::size_t i, double v) {
  if (!(v >= 0 && v <= 255) || v != std::floor(v))
  {
    std::string t;
    append_double(t, v);
    fail(path, "vertex " + std::to_string(i) + " has label " + t + ", not an integer in 0..255");
  }
  b.labels[i] = static_cast<std::uint8_t>(v);
}

/// Fan-triangulates polygon `poly` (vertex indices as read) into b.tris.
void add_polygon(const std::string& path, Body& b, std::size_t f, const std::vector<long long>& poly) {
  if (poly.size() < 3)
    fail(path, "face " + std::to_string(f) + " has " + std::to_string(poly.size()) + " vertices (at least 3 needed)");
  for (long long v : poly)
    if (v < 0 || v > std::numeric_limits<int>::max())
      fail(path, "face " + std::to_string(f) + " has vertex index " + std::to_string(v) + " out of range");
  for (std::size_t k = 1; k + 1 < poly.size(); ++k)
    b.tris.push_back({static_cast<int>(poly[0]), static_cast<int>(poly[k]), static_cast<int>(poly[k + 1])});
}

/// Rows to allocate for `e`: its count, capped by the number of complete records that
/// `remaining` bytes can hold when each needs at least `min_record` bytes. A truncated file then
/// fails with "file ends after k of n" before a row beyond the cap is written, and an absurd
/// count in a small file allocates nothing large.
std::size_t rows_to_allocate(const Element& e, std::size_t remaining, std::size_t min_record) {
  return min_record == 0 ? e.count : std::min(e.count, remaining / min_record);
}

/// Copies the decoded scalar values `vals` (one per vertex property) of vertex `i` into `b`.
void store_vertex(const std::string& path, Body& b, const VertexLayout& L, std::size_t i,
                  const std::vector<double>& vals) {
  const auto ii = static_cast<Eigen::Index>(i);
  const auto v = [&](int k) { return vals[static_cast<std::size_t>(k)]; };
  b.P(ii, 0) = v(L.x);
  b.P(ii, 1) = v(L.y);
  b.P(ii, 2) = v(L.z);
  if (L.nx >= 0) {
    b.N(ii, 0) = v(L.nx);
    b.N(ii, 1) = v(L.ny);
    b.N(ii, 2) = v(L.nz);
  }
  if (L.label >= 0) set_label(path, b, i, v(L.label));
}

// ---------------------------------------------------------------------------------------------
// Binary bodies

void read_binary_body(const std::string& path, const std::string& data, const Header& h, const Wanted& w,
                      Body& b) {
  const bool swap = (h.format == Format::BinaryLE) != host_is_little_endian();
  const char* p = data.data() + h.body_offset;
  const char* const end = data.data() + data.size();
  std::vector<long long> poly;
  for (const Element& e : h.elements) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face" && w.faces;
    if (!e.has_list()) {
      std::size_t rec = 0;
      std::vector<std::size_t> off;
      for (const auto& pr : e.props) {
        off.push_back(rec);
        rec += ptype_size(pr.type);
      }
      const std::size_t avail = static_cast<std::size_t>(end - p);
      if (rec > 0 && avail / rec < e.count) fail(path, short_of(e.name, avail / rec, e.count));
      if (is_vertex) {
        const VertexLayout L = vertex_layout(path, e, w);
        const auto T = [&](int i) { return e.props[static_cast<std::size_t>(i)].type; };
        const auto O = [&](int i) { return off[static_cast<std::size_t>(i)]; };
        b.P.resize(static_cast<Eigen::Index>(e.count), 3);
        if (L.nx >= 0) b.N.resize(static_cast<Eigen::Index>(e.count), 3);
        if (L.label >= 0) b.labels.assign(e.count, 0);
        for (std::size_t i = 0; i < e.count; ++i) {
          const char* r = p + i * rec;
          const auto ii = static_cast<Eigen::Index>(i);
          b.P(ii, 0) = load_as_double(r + O(L.x), T(L.x), swap);
          b.P(ii, 1) = load_as_double(r + O(L.y), T(L.y), swap);
          b.P(ii, 2) = load_as_double(r + O(L.z), T(L.z), swap);
          if (L.nx >= 0) {
            b.N(ii, 0) = load_as_double(r + O(L.nx), T(L.nx), swap);
            b.N(ii, 1) = load_as_double(r + O(L.ny), T(L.ny), swap);
            b.N(ii, 2) = load_as_double(r + O(L.nz), T(L.nz), swap);
          }
          if (L.label >= 0) set_label(path, b, i, load_as_double(r + O(L.label), T(L.label), swap));
        }
      } else if (is_face) {
        face_list_index(path, e);  // throws: a face element without a list
      }
      p += rec * e.count;
      continue;
    }
    // Elements with list properties: walk record by record.
    const int fl = is_face ? face_list_index(path, e) : -1;
    VertexLayout L;
    std::vector<double> vals(e.props.size(), 0.0);
    if (is_vertex) {
      std::size_t min_rec = 0;
      for (const auto& pr : e.props) min_rec += ptype_size(pr.is_list ? pr.count_type : pr.type);
      const auto rows = rows_to_allocate(e, static_cast<std::size_t>(end - p), min_rec);
      L = vertex_layout(path, e, w);
      b.P.resize(static_cast<Eigen::Index>(rows), 3);
      if (L.nx >= 0) b.N.resize(static_cast<Eigen::Index>(rows), 3);
      if (L.label >= 0) b.labels.assign(rows, 0);
    }
    for (std::size_t i = 0; i < e.count; ++i) {
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const Property& pr = e.props[k];
        if (!pr.is_list) {
          if (static_cast<std::size_t>(end - p) < ptype_size(pr.type)) fail(path, short_of(e.name, i, e.count));
          if (is_vertex) vals[k] = load_as_double(p, pr.type, swap);
          p += ptype_size(pr.type);
          continue;
        }
        const std::size_t cs = ptype_size(pr.count_type);
        if (static_cast<std::size_t>(end - p) < cs) fail(path, short_of(e.name, i, e.count));
        const double cnt = load_as_double(p, pr.count_type, swap);
        p += cs;
        if (cnt < 0) fail(path, "'" + e.name + "' element " + std::to_string(i) + " has a negative list length");
        const std::size_t n = static_cast<std::size_t>(cnt);
        const std::size_t is = ptype_size(pr.type);
        if (static_cast<std::size_t>(end - p) / is < n) fail(path, short_of(e.name, i, e.count));
        if (static_cast<int>(k) == fl) {
          poly.resize(n);
          for (std::size_t j = 0; j < n; ++j)
            poly[j] = static_cast<long long>(load_as_double(p + j * is, pr.type, swap));
          add_polygon(path, b, i, poly);
        }
        p += n * is;
      }
      if (is_vertex) store_vertex(path, b, L, i, vals);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// ASCII bodies: whitespace-separated tokens, element instances in header order.

class Scanner {
 public:
  Scanner(std::string_view s, std::size_t line) : s_(s), line_(line + 1) {}
  bool next(std::string_view& tok) {
    while (pos_ < s_.size() && Tokens::is_space(s_[pos_])) {
      if (s_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= s_.size()) return false;
    const std::size_t b = pos_;
    while (pos_ < s_.size() && !Tokens::is_space(s_[pos_])) ++pos_;
    tok = s_.substr(b, pos_ - b);
    return true;
  }
  std::size_t line() const { return line_; }

 private:
  std::string_view s_;
  std::size_t pos_ = 0;
  std::size_t line_;
};

void read_ascii_body(const std::string& path, const std::string& data, const Header& h, const Wanted& w,
                     Body& b) {
  Scanner sc(std::string_view(data).substr(h.body_offset), h.body_line);
  std::vector<double> rec;
  std::vector<long long> poly;
  std::string_view tok;
  const auto number = [&](const Element& e, std::size_t i, const Property& pr) {
    if (!sc.next(tok)) fail(path, short_of(e.name, i, e.count));
    double v;
    if (!parse_double(tok, v))
      fail(path, at_line(sc.line()) + "'" + std::string(tok) + "' is not a number ('" + e.name + "' element " +
                     std::to_string(i) + ", property '" + pr.name + "')");
    return v;
  };
  for (const Element& e : h.elements) {
    const bool is_vertex = e.name == "vertex";
    const bool is_face = e.name == "face" && w.faces;
    VertexLayout L;
    int fl = -1;
    if (is_vertex) {
      // Each property needs at least one character and one separator.
      const auto rows = rows_to_allocate(e, data.size() - h.body_offset + 1, 2 * e.props.size());
      L = vertex_layout(path, e, w);
      b.P.resize(static_cast<Eigen::Index>(rows), 3);
      if (L.nx >= 0) b.N.resize(static_cast<Eigen::Index>(rows), 3);
      if (L.label >= 0) b.labels.assign(rows, 0);
      rec.resize(e.props.size());
    }
    if (is_face) fl = face_list_index(path, e);
    for (std::size_t i = 0; i < e.count; ++i) {
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const Property& pr = e.props[k];
        if (!pr.is_list) {
          const double v = number(e, i, pr);
          if (is_vertex) rec[k] = v;
          continue;
        }
        const double cnt = number(e, i, pr);
        if (!(cnt >= 0) || cnt != std::floor(cnt))
          fail(path, at_line(sc.line()) + "bad list length in '" + e.name + "' element " + std::to_string(i));
        const auto n = static_cast<std::size_t>(cnt);
        if (static_cast<int>(k) == fl) poly.resize(n);
        for (std::size_t j = 0; j < n; ++j) {
          const double v = number(e, i, pr);
          if (static_cast<int>(k) == fl) {
            if (v != std::floor(v))
              fail(path, at_line(sc.line()) + "face " + std::to_string(i) + " has a non-integer vertex index");
            poly[j] = static_cast<long long>(v);
          }
        }
        if (static_cast<int>(k) == fl) add_polygon(path, b, i, poly);
      }
      if (is_vertex) store_vertex(path, b, L, i, rec);
    }
  }
}

Body read_ply(const std::string& path, const std::string& data, const Wanted& w, Header& h) {
  h = parse_header(path, data);
  bool has_vertex = false;
  for (const auto& e : h.elements) has_vertex |= e.name == "vertex";
  if (!has_vertex) fail(path, "PLY file has no 'vertex' element");
  Body b;
  if (h.format == Format::Ascii) read_ascii_body(path, data, h, w, b);
  else read_binary_body(path, data, h, w, b);
  for (Eigen::Index i = 0; i < b.P.rows(); ++i)
    if (!b.P.row(i).allFinite()) fail(path, "vertex " + std::to_string(i) + " has a NaN or Inf coordinate");
  for (Eigen::Index i = 0; i < b.N.rows(); ++i)
    if (!b.N.row(i).allFinite()) fail(path, "vertex " + std::to_string(i) + " has a NaN or Inf normal");
  return b;
}

std::size_t element_count(const Header& h, const std::string& name) {
  for (const auto& e : h.elements)
    if (e.name == name) return e.count;
  return 0;
}

}  // namespace

PointCloud read_ply_point_cloud(const std::string& path, const std::string& data) {
  Header h;
  Body b = read_ply(path, data, Wanted{true, true, false}, h);
  const std::size_t nf = element_count(h, "face");
  if (nf > 0)
    fail(path, "PLY file has " + std::to_string(nf) + " faces: it is a mesh, not a point cloud (read it as a mesh)");
  if (b.P.rows() == 0) fail(path, "PLY file contains no points");
  PointCloud c;
  c.P = std::move(b.P);
  c.N = std::move(b.N);
  c.labels = std::move(b.labels);
  c.validate(path);
  return c;
}

TriangleMesh read_ply_mesh(const std::string& path, const std::string& data) {
  Header h;
  Body b = read_ply(path, data, Wanted{false, false, true}, h);
  if (element_count(h, "face") == 0)
    fail(path, "PLY file has no faces: it is a point cloud, not a mesh");
  TriangleMesh m;
  m.V = std::move(b.P);
  m.F.resize(static_cast<Eigen::Index>(b.tris.size()), 3);
  for (std::size_t f = 0; f < b.tris.size(); ++f)
    for (int c = 0; c < 3; ++c) m.F(static_cast<Eigen::Index>(f), c) = b.tris[f][static_cast<std::size_t>(c)];
  m.validate(path);
  return m;
}

// ---------------------------------------------------------------------------------------------
// Writer

namespace {

template <typename T>
char* store_le(char* dst, T v) {
  std::memcpy(dst, &v, sizeof(T));
  if (!host_is_little_endian())
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(dst[i], dst[sizeof(T) - 1 - i]);
  return dst + sizeof(T);
}

}  // namespace

void write_ply_point_cloud(const std::string& path, const PointCloud& cloud, PlyEncoding encoding) {
  cloud.validate(path);
  const bool normals = cloud.has_normals();
  const bool labels = cloud.has_labels();
  const bool binary = encoding == PlyEncoding::BinaryLittleEndian;
  std::string header = "ply\n";
  header += binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n";
  header += "comment written by rfeps\n";
  header += "element vertex " + std::to_string(cloud.size()) + "\n";
  header += "property double x\nproperty double y\nproperty double z\n";
  if (normals) header += "property double nx\nproperty double ny\nproperty double nz\n";
  if (labels) header += "property uchar label\n";
  header += "end_header\n";
  const std::size_t n = static_cast<std::size_t>(cloud.size());
  write_file_atomic(
      path,
      [&](std::ostream& os) {
        os.write(header.data(), static_cast<std::streamsize>(header.size()));
        if (binary) {
          const std::size_t rec = 24 + (normals ? 24 : 0) + (labels ? 1 : 0);
          std::string buf(rec * n, '\0');
          char* d = buf.data();
          for (std::size_t i = 0; i < n; ++i) {
            const auto ii = static_cast<Eigen::Index>(i);
            for (int c = 0; c < 3; ++c) d = store_le(d, cloud.P(ii, c));
            if (normals)
              for (int c = 0; c < 3; ++c) d = store_le(d, cloud.N(ii, c));
            if (labels) d = store_le(d, cloud.labels[i]);
          }
          os.write(buf.data(), static_cast<std::streamsize>(buf.size()));
        } else {
          std::string buf;
          buf.reserve(n * (normals ? 120 : 60));
          for (std::size_t i = 0; i < n; ++i) {
            append_point_row(buf, cloud, static_cast<Eigen::Index>(i), normals);
            if (labels) {
              buf += ' ';
              buf += std::to_string(static_cast<int>(cloud.labels[i]));
            }
            buf += '\n';
          }
          os.write(buf.data(), static_cast<std::streamsize>(buf.size()));
        }
      },
      true);
}

}  // namespace rfeps::io_internal
