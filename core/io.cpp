/// \file io.cpp
/// Format dispatch by extension, XYZ/XYZN point clouds and polyline-OBJ feature curves.
///
/// Which code does what (issue 2 asks to use a library where one does the job):
/// - CGAL 5.5 writes meshes (PLY, OFF, OBJ, STL ASCII/binary): core/io_cgal.cpp.
/// - Hand-written, because CGAL's readers return only `bool` and print their reason to std::cerr
///   (so no error naming the problem is possible) and CGAL's point-set writers assert on empty
///   input and print to std::cerr:
///   every reader (core/io_ply.cpp, core/io_mesh_formats.cpp, XYZ here), the point-cloud writers
///   (PLY in core/io_ply.cpp, XYZ here), and feature curves (CGAL has no polyline OBJ I/O).

#include "core/atomic_file.h"
#include "core/io_internal.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <vector>

namespace rfeps {

namespace io_internal {

void fail(const std::string& path, const std::string& what) { throw InvalidInputError(path + ": " + what); }

std::string at_line(std::size_t line) { return "line " + std::to_string(line) + ": "; }

std::string load_file(const std::string& path) {
  // Same checks and messages as read_text_file(), but one read into a buffer of the right size
  // (read_text_file's stringstream copy took 60% of the time of reading a 60 MB ASCII STL).
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path + ": file does not exist");
  if (fs::is_directory(path, ec)) throw IoError(path + ": is a directory, not a file");
  std::ifstream is(path, std::ios::binary);
  if (!is) throw IoError(path + ": cannot open file (" + std::strerror(errno) + ")");
  is.seekg(0, std::ios::end);
  const std::streamoff size = is.tellg();
  if (size < 0) throw IoError(path + ": cannot determine the file size");
  is.seekg(0, std::ios::beg);
  std::string data(static_cast<std::size_t>(size), '\0');
  if (size > 0 && !is.read(data.data(), size)) throw IoError(path + ": read failed");
  if (data.empty()) fail(path, "file is empty");
  return data;
}

}  // namespace io_internal

using namespace io_internal;

namespace {

bool is_cloud_ext(const std::string& e) { return e == "ply" || e == "xyz" || e == "xyzn" || e == "pwn"; }
bool is_mesh_ext(const std::string& e) { return e == "ply" || e == "off" || e == "obj" || e == "stl"; }

const char* kCloudExts = ".ply, .xyz, .xyzn, .pwn";
const char* kMeshExts = ".ply, .off, .obj, .stl";

[[noreturn]] void bad_extension(const std::string& path, const std::string& ext, bool want_cloud) {
  const std::string e = ext.empty() ? std::string("no file extension") : "unknown extension '." + ext + "'";
  if (want_cloud && is_mesh_ext(ext))
    fail(path, "." + ext + " is a mesh format, not a point cloud format (point clouds: " + kCloudExts + ")");
  if (!want_cloud && is_cloud_ext(ext))
    fail(path, "." + ext + " is a point cloud format, not a mesh format (meshes: " + kMeshExts + ")");
  fail(path, e + " (" + (want_cloud ? "point clouds: " + std::string(kCloudExts)
                                                  : "meshes: " + std::string(kMeshExts)) + ")");
}

// XYZ: one point per line, "x y z" (.xyz) or "x y z nx ny nz" (.xyzn, .pwn; .xyz also accepts 6
// columns). Blank lines and '#' comments are skipped. A first line holding a single integer is
// taken as the point count (some PWN writers emit it) and checked.
PointCloud read_xyz(const std::string& path, const std::string& data, bool need_normals) {
  LineReader lines(data);
  std::string_view raw;
  std::vector<double> vals;
  int cols = 0;
  long long declared = -1;
  bool first = true;
  std::array<double, 7> row{};
  while (lines.next(raw)) {
    const std::string_view line = strip_comment(raw);
    if (line.empty()) continue;
    const std::size_t ln = lines.line_number();
    Tokens tk(line);
    std::string_view tok;
    int n = 0;
    while (tk.next(tok)) {
      if (n >= 7) {  // too many columns: count them for the message only
        ++n;
        continue;
      }
      if (!parse_double(tok, row[static_cast<std::size_t>(n)]))
        fail(path, at_line(ln) + "'" + std::string(tok) + "' is not a number");
      ++n;
    }
    if (first) {
      first = false;
      long long c = 0;
      if (n == 1 && parse_int(line, c) && c >= 0) {
        declared = c;
        continue;
      }
    }
    if (cols == 0) {
      if (need_normals && n != 6)
        fail(path, at_line(ln) + "expected 6 numbers (x y z nx ny nz), found " + std::to_string(n));
      if (n != 3 && n != 6) fail(path, at_line(ln) + "expected 3 or 6 numbers (x y z [nx ny nz]), found " + std::to_string(n));
      cols = n;
    } else if (n != cols) {
      fail(path, at_line(ln) + "expected " + std::to_string(cols) + " numbers like the previous lines, found " +
                     std::to_string(n));
    }
    for (int c = 0; c < n; ++c)
      if (!std::isfinite(row[static_cast<std::size_t>(c)]))
        fail(path, at_line(ln) + (c < 3 ? "NaN or Inf coordinate" : "NaN or Inf normal"));
    vals.insert(vals.end(), row.begin(), row.begin() + n);
  }
  const std::size_t np = cols ? vals.size() / static_cast<std::size_t>(cols) : 0;
  if (declared >= 0 && static_cast<std::size_t>(declared) != np)
    fail(path, "header says " + std::to_string(declared) + " points, file has " + std::to_string(np) +
                   (static_cast<std::size_t>(declared) > np ? " (file shorter than its header says)" : ""));
  if (np == 0) fail(path, "file contains no points");
  PointCloud c;
  c.P.resize(static_cast<Eigen::Index>(np), 3);
  if (cols == 6) c.N.resize(static_cast<Eigen::Index>(np), 3);
  for (std::size_t i = 0; i < np; ++i)
    for (int k = 0; k < cols; ++k) {
      const double v = vals[i * static_cast<std::size_t>(cols) + static_cast<std::size_t>(k)];
      if (k < 3) c.P(static_cast<Eigen::Index>(i), k) = v;
      else c.N(static_cast<Eigen::Index>(i), k - 3) = v;
    }
  return c;
}

void write_xyz(const std::string& path, const PointCloud& cloud, bool normals) {
  cloud.validate(path);
  if (normals && !cloud.has_normals())
    fail(path, "the point cloud has no normals, which ." + file_extension(path) + " requires (use .xyz)");
  write_file_atomic(
      path,
      [&](std::ostream& os) {
        std::string buf;
        const std::size_t n = static_cast<std::size_t>(cloud.size());
        buf.reserve(n * (normals ? 120 : 60));
        for (std::size_t i = 0; i < n; ++i) {
          append_point_row(buf, cloud, static_cast<Eigen::Index>(i), normals);
          buf += '\n';
        }
        os.write(buf.data(), static_cast<std::streamsize>(buf.size()));
      },
      true);
}

}  // namespace

std::string file_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  if (!e.empty() && e.front() == '.') e.erase(0, 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

PointCloud read_point_cloud(const std::string& path) {
  const std::string ext = file_extension(path);
  if (!is_cloud_ext(ext)) bad_extension(path, ext, true);
  const std::string data = load_file(path);
  PointCloud c = ext == "ply" ? read_ply_point_cloud(path, data) : read_xyz(path, data, ext != "xyz");
  c.validate(path);
  return c;
}

void write_point_cloud(const std::string& path, const PointCloud& cloud, PlyEncoding encoding) {
  const std::string ext = file_extension(path);
  if (!is_cloud_ext(ext)) bad_extension(path, ext, true);
  if (ext == "ply") write_ply_point_cloud(path, cloud, encoding);
  else write_xyz(path, cloud, ext != "xyz");
}

TriangleMesh read_mesh(const std::string& path) {
  const std::string ext = file_extension(path);
  if (!is_mesh_ext(ext)) bad_extension(path, ext, false);
  const std::string data = load_file(path);
  TriangleMesh m;
  if (ext == "ply") m = read_ply_mesh(path, data);
  else if (ext == "off") m = read_off(path, data);
  else if (ext == "obj") m = read_obj(path, data);
  else m = read_stl(path, data);
  m.validate(path);
  return m;
}

void write_mesh(const std::string& path, const TriangleMesh& mesh, PlyEncoding encoding) {
  const std::string ext = file_extension(path);
  if (!is_mesh_ext(ext)) bad_extension(path, ext, false);
  write_mesh_cgal(path, mesh, ext, encoding);
}

// ---------------------------------------------------------------------------------------------
// Feature curves: polyline OBJ. Each curve's points become consecutive `v` lines and one `l` line
// lists them (a closed curve repeats its first point, so it also repeats the vertex).

void write_feature_curves(const std::string& path, const FeatureCurves& curves) {
  if (file_extension(path) != "obj")
    fail(path, "feature curves are written as polyline .obj, not '." + file_extension(path) + "'");
  for (std::size_t k = 0; k < curves.curves.size(); ++k) {
    const Points& c = curves.curves[k];
    if (c.rows() < 2) fail(path, "feature curve " + std::to_string(k) + " has " + std::to_string(c.rows()) + " points (at least 2 needed)");
    if (!c.allFinite()) fail(path, "feature curve " + std::to_string(k) + " has a NaN or Inf coordinate");
  }
  write_file_atomic(
      path,
      [&](std::ostream& os) {
        std::string buf = "# rfeps feature curves: " + std::to_string(curves.size()) + " polylines\n";
        for (const Points& c : curves.curves)
          for (Eigen::Index i = 0; i < c.rows(); ++i) {
            buf += "v";
            for (int d = 0; d < 3; ++d) {
              buf += ' ';
              append_double(buf, c(i, d));
            }
            buf += '\n';
          }
        std::size_t base = 1;
        for (const Points& c : curves.curves) {
          buf += "l";
          for (Eigen::Index i = 0; i < c.rows(); ++i) {
            buf += ' ';
            buf += std::to_string(base + static_cast<std::size_t>(i));
          }
          buf += '\n';
          base += static_cast<std::size_t>(c.rows());
        }
        os.write(buf.data(), static_cast<std::streamsize>(buf.size()));
      },
      true);
}

FeatureCurves read_feature_curves(const std::string& path) {
  if (file_extension(path) != "obj")
    fail(path, "feature curves are read from polyline .obj, not '." + file_extension(path) + "'");
  const std::string data = load_file(path);
  LineReader lines(data);
  std::string_view raw;
  std::vector<std::array<double, 3>> V;
  struct Poly {
    std::vector<long long> idx;  // 0-based, range-checked at the end
    std::size_t line;
  };
  std::vector<Poly> polys;
  while (lines.next(raw)) {
    const std::string_view line = strip_comment(raw);
    if (line.empty()) continue;
    const std::size_t ln = lines.line_number();
    Tokens tk(line);
    std::string_view kw, tok;
    tk.next(kw);
    if (kw == "v") {
      std::array<double, 3> p{};
      for (int c = 0; c < 3; ++c) {
        if (!tk.next(tok)) fail(path, at_line(ln) + "vertex has fewer than 3 coordinates");
        if (!parse_double(tok, p[static_cast<std::size_t>(c)]))
          fail(path, at_line(ln) + "'" + std::string(tok) + "' is not a number");
      }
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
        fail(path, at_line(ln) + "vertex has a NaN or Inf coordinate");
      V.push_back(p);
    } else if (kw == "l") {
      Poly pl{{}, ln};
      while (tk.next(tok)) {
        long long v = 0;
        if (!parse_int(tok.substr(0, tok.find('/')), v) || v == 0)
          fail(path, at_line(ln) + "'" + std::string(tok) + "' is not a vertex index");
        if (v < 0) {
          v += static_cast<long long>(V.size());
          if (v < 0) fail(path, at_line(ln) + "relative vertex index out of range");
        } else {
          v -= 1;
        }
        pl.idx.push_back(v);
      }
      if (pl.idx.size() < 2) fail(path, at_line(ln) + "polyline has fewer than 2 vertices");
      polys.push_back(std::move(pl));
    } else if (kw == "f") {
      fail(path, at_line(ln) + "face ('f') in a feature-curve file: this looks like a mesh");
    }
  }
  FeatureCurves fc;
  for (const Poly& pl : polys) {
    Points c(static_cast<Eigen::Index>(pl.idx.size()), 3);
    for (std::size_t i = 0; i < pl.idx.size(); ++i) {
      const long long v = pl.idx[i];
      if (v >= static_cast<long long>(V.size()))
        fail(path, at_line(pl.line) + "vertex index " + std::to_string(v + 1) + " out of range 1.." +
                       std::to_string(V.size()));
      for (int d = 0; d < 3; ++d)
        c(static_cast<Eigen::Index>(i), d) = V[static_cast<std::size_t>(v)][static_cast<std::size_t>(d)];
    }
    fc.curves.push_back(std::move(c));
  }
  if (fc.curves.empty() && !V.empty()) fail(path, "OBJ file has vertices but no polylines ('l' lines)");
  return fc;
}

}  // namespace rfeps
