/// \file io_cgal.cpp
/// Mesh writers (PLY, OFF, OBJ, STL) through CGAL 5.5's polygon-soup writers
/// (CGAL::IO::write_PLY / write_OFF / write_OBJ / write_STL). They do the job: exact ASCII output
/// with stream_precision(17), binary PLY and STL, no printing. This is the only I/O source that
/// includes CGAL. Writing goes through write_file_atomic, so a failure leaves no partial file.

#include "core/atomic_file.h"
#include "core/io_internal.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/IO/STL.h>

#include <array>
#include <ostream>
#include <vector>

namespace rfeps::io_internal {

void write_mesh_cgal(const std::string& path, const TriangleMesh& mesh, const std::string& ext,
                     PlyEncoding encoding) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  mesh.validate(path);
  std::vector<K::Point_3> pts;
  pts.reserve(static_cast<std::size_t>(mesh.V.rows()));
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) pts.emplace_back(mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2));
  std::vector<std::array<std::size_t, 3>> tris;
  tris.reserve(static_cast<std::size_t>(mesh.F.rows()));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    tris.push_back({static_cast<std::size_t>(mesh.F(f, 0)), static_cast<std::size_t>(mesh.F(f, 1)),
                    static_cast<std::size_t>(mesh.F(f, 2))});
  const bool binary = encoding == PlyEncoding::BinaryLittleEndian;
  const auto np = CGAL::parameters::stream_precision(17);
  write_file_atomic(
      path,
      [&](std::ostream& os) {
        bool ok = false;
        if (ext == "ply") {
          if (binary) CGAL::IO::set_binary_mode(os);
          else CGAL::IO::set_ascii_mode(os);
          ok = CGAL::IO::write_PLY(os, pts, tris, np);
        } else if (ext == "off") {
          CGAL::IO::set_ascii_mode(os);
          ok = CGAL::IO::write_OFF(os, pts, tris, np);
        } else if (ext == "obj") {
          ok = CGAL::IO::write_OBJ(os, pts, tris, np);
        } else if (ext == "stl") {
          if (binary) CGAL::IO::set_binary_mode(os);
          else CGAL::IO::set_ascii_mode(os);
          ok = CGAL::IO::write_STL(os, pts, tris, np);
        } else {
          throw InvalidInputError(path + ": unknown mesh extension '." + ext + "'");
        }
        if (!ok) throw IoError(path + ": writing the ." + ext + " file failed");
      },
      true);
}

}  // namespace rfeps::io_internal
