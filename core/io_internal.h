#pragma once
/// \file io_internal.h
/// Internal helpers shared by the I/O sources (core/io*.cpp). Not part of the public API:
/// include core/io.h instead.

#include "core/errors.h"
#include "core/io.h"
#include "core/types.h"

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace rfeps::io_internal {

/// Throws InvalidInputError("<path>: <what>").
[[noreturn]] void fail(const std::string& path, const std::string& what);

/// Reads the whole file; IoError when missing/unreadable, InvalidInputError when empty.
std::string load_file(const std::string& path);

/// "line N: " prefix for messages.
std::string at_line(std::size_t line);

/// Parses the whole token as a double (locale-independent, accepts a leading '+', "nan", "inf").
inline bool parse_double(std::string_view tok, double& v) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  if (tok.empty()) return false;
  const char* end = tok.data() + tok.size();
  const auto r = std::from_chars(tok.data(), end, v);
  return r.ec == std::errc() && r.ptr == end;
}

/// Parses the whole token as a signed integer.
inline bool parse_int(std::string_view tok, long long& v) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  if (tok.empty()) return false;
  const char* end = tok.data() + tok.size();
  const auto r = std::from_chars(tok.data(), end, v);
  return r.ec == std::errc() && r.ptr == end;
}

/// Splits a buffer into lines ('\n' or "\r\n"), counting them from 1.
class LineReader {
 public:
  explicit LineReader(std::string_view data) : data_(data) {}
  /// Next line without its terminator; false at the end of the buffer.
  bool next(std::string_view& line) {
    if (pos_ >= data_.size()) return false;
    std::size_t e = data_.find('\n', pos_);
    if (e == std::string_view::npos) e = data_.size();
    line = data_.substr(pos_, e - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = e + 1;
    ++line_;
    return true;
  }
  std::size_t line_number() const { return line_; }
  std::size_t offset() const { return pos_; }

 private:
  std::string_view data_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
};

/// Whitespace-separated tokens of one line.
class Tokens {
 public:
  explicit Tokens(std::string_view s) : s_(s) {}
  bool next(std::string_view& tok) {
    std::size_t i = 0;
    while (i < s_.size() && is_space(s_[i])) ++i;
    if (i == s_.size()) {
      s_ = {};
      return false;
    }
    std::size_t j = i;
    while (j < s_.size() && !is_space(s_[j])) ++j;
    tok = s_.substr(i, j - i);
    s_.remove_prefix(j);
    return true;
  }
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }

 private:
  std::string_view s_;
};

/// Drops a '#' comment and surrounding whitespace.
inline std::string_view strip_comment(std::string_view line) {
  const std::size_t h = line.find('#');
  if (h != std::string_view::npos) line = line.substr(0, h);
  while (!line.empty() && Tokens::is_space(line.back())) line.remove_suffix(1);
  while (!line.empty() && Tokens::is_space(line.front())) line.remove_prefix(1);
  return line;
}

/// Shortest decimal text that reads back to exactly `v` (std::to_chars), appended to `out`.
inline void append_double(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, r.ptr);
}

/// Appends row `i` of the cloud as ASCII "x y z[ nx ny nz]" (no line end), exact round trip.
inline void append_point_row(std::string& out, const PointCloud& cloud, Eigen::Index i, bool normals) {
  for (int c = 0; c < 3; ++c) {
    if (c) out += ' ';
    append_double(out, cloud.P(i, c));
  }
  if (normals)
    for (int c = 0; c < 3; ++c) {
      out += ' ';
      append_double(out, cloud.N(i, c));
    }
}

// Format-specific readers and writers; `data` is the whole file content.
PointCloud read_ply_point_cloud(const std::string& path, const std::string& data);
TriangleMesh read_ply_mesh(const std::string& path, const std::string& data);
void write_ply_point_cloud(const std::string& path, const PointCloud& cloud, PlyEncoding encoding);

TriangleMesh read_off(const std::string& path, const std::string& data);
TriangleMesh read_obj(const std::string& path, const std::string& data);
TriangleMesh read_stl(const std::string& path, const std::string& data);

/// Mesh writers backed by CGAL (core/io_cgal.cpp); `ext` is "ply", "off", "obj" or "stl".
void write_mesh_cgal(const std::string& path, const TriangleMesh& mesh, const std::string& ext,
                     PlyEncoding encoding);

}  // namespace rfeps::io_internal
