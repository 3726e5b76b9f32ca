#pragma once
/// \file io.h
/// Reading and writing point clouds and meshes.
///
/// Formats, chosen by the file extension (case-insensitive):
/// - point clouds: .ply (ASCII or binary little-endian; vertex properties x y z, optional
///   nx ny nz, optional uchar `label`), .xyz (x y z per line), .xyzn / .pwn (x y z nx ny nz);
/// - meshes: .ply, .off, .obj, .stl (ASCII or binary).
/// Every reader validates what it read (counts, NaN/Inf, face indices) and throws IoError or
/// InvalidInputError with a message that names the file and the problem. Every writer is atomic
/// (temporary file, then rename), so a failed write leaves no partial output.

#include "core/types.h"

#include <string>

namespace rfeps {

enum class PlyEncoding { Ascii, BinaryLittleEndian };

PointCloud read_point_cloud(const std::string& path);
void write_point_cloud(const std::string& path, const PointCloud& cloud,
                       PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);

TriangleMesh read_mesh(const std::string& path);
/// `.stl` is written binary when `encoding` is BinaryLittleEndian, ASCII otherwise.
void write_mesh(const std::string& path, const TriangleMesh& mesh,
                PlyEncoding encoding = PlyEncoding::BinaryLittleEndian);

/// Feature curves as a polyline OBJ (`v` lines and `l` lines), readable by common viewers.
void write_feature_curves(const std::string& path, const FeatureCurves& curves);
FeatureCurves read_feature_curves(const std::string& path);

/// Lower-case extension of `path` without the dot ("ply", "off", ...).
std::string file_extension(const std::string& path);

}  // namespace rfeps
