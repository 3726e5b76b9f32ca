#pragma once
/// \file io.h
/// Reading and writing point clouds, meshes and feature curves.
///
/// Formats, chosen by the file extension (case-insensitive):
/// - point clouds: .ply (ASCII, binary little-endian; binary big-endian is read too; vertex
///   properties x y z of any PLY number type, optional nx ny nz, optional integer `label`, other
///   properties and elements skipped; written as double x y z [nx ny nz] [uchar label]),
///   .xyz ("x y z" per line; 6 columns are read as x y z nx ny nz; written without normals and
///   labels), .xyzn / .pwn ("x y z nx ny nz"; a leading line holding only the point count is
///   accepted and checked);
/// - meshes: .ply, .off (OFF/COFF/NOFF, ASCII), .obj (`v`/`f` lines; `f 1/2/3` style and negative
///   indices), .stl (ASCII or binary, detected from the content). Polygons with more than 3
///   vertices are fan-triangulated. STL stores corners per triangle: exactly equal positions are
///   merged on read, so the mesh is indexed (vertices in order of first appearance).
/// ASCII output is exact: point clouds use the shortest round-trip decimal form, meshes 17
/// significant digits. Binary STL stores float32, so it rounds coordinates.
///
/// A file of the other kind is refused: a point-cloud extension for read_mesh/write_mesh and
/// vice versa, a PLY with faces for read_point_cloud, a PLY/OFF/OBJ without faces for read_mesh.
///
/// Errors: every message starts with the file path. IoError: the file is missing, a directory,
/// unreadable, or cannot be created. InvalidInputError: unknown extension, empty file, unreadable or
/// unsupported header, file shorter than its header says, non-numeric tokens, NaN/Inf coordinates,
/// face indices out of range, faces with fewer than 3 vertices, a binary STL whose size does not
/// match its triangle count, labels outside PointLabel, writing invalid data (see validate()).
/// Every writer is atomic (temporary file, then rename), so a failed write leaves no partial
/// output and an existing file is kept unchanged.

#include "core/types.h"

#include <string>

namespace rfeps {

enum class PlyEncoding { Ascii, BinaryLittleEndian };

/// Reads a point cloud (.ply, .xyz, .xyzn, .pwn). Output: P #P by 3 (at least one point), N #P by 3
/// or empty, labels #P or empty. Throws IoError / InvalidInputError as listed above.
PointCloud read_point_cloud(const std::string& path);
/// Writes `cloud` (validated first: sizes, NaN/Inf, labels). `encoding` applies to .ply only.
void write_point_cloud(const std::string& path, const PointCloud& cloud,
                       PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);

/// Reads a triangle mesh (.ply, .off, .obj, .stl). Output: V #V by 3, F #F by 3 (at least one
/// face, indices in [0, #V)). Throws IoError / InvalidInputError as listed above.
TriangleMesh read_mesh(const std::string& path);
/// Writes `mesh` (validated first: NaN/Inf, face indices) through CGAL's writers.
/// `.ply` and `.stl` are written binary when `encoding` is BinaryLittleEndian, ASCII otherwise;
/// `.off` and `.obj` are always ASCII.
void write_mesh(const std::string& path, const TriangleMesh& mesh,
                PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);

/// Feature curves as a polyline OBJ (`v` lines and one `l` line per curve), readable by common
/// viewers. Each curve needs at least 2 points; the path must end in `.obj`. Reading refuses `f`
/// lines (a mesh) and a file with vertices but no `l` lines.
void write_feature_curves(const std::string& path, const FeatureCurves& curves);
FeatureCurves read_feature_curves(const std::string& path);

/// Lower-case extension of `path` without the dot ("ply", "off", ...).
std::string file_extension(const std::string& path);

}  // namespace rfeps
