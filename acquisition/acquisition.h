#pragma once
/// \file acquisition.h
/// Realistic acquisition of a ground-truth mesh (issue 23; the scanner casts its rays with
/// render/raycast.h, the renderer's Embree ray caster): besides the area-uniform samples of
/// gt/sampling.h, the point sets real scans of CAD parts are: virtual range scans from a few
/// viewpoints (occlusion, noise along the ray growing with depth and grazing angle, dropout at
/// grazing angles, per-view misregistration), outliers, uneven density and missing regions. Each
/// kind is a named, seeded model with documented parameters (configs/README.md, "Acquisition"),
/// in the ground truth's own units; lengths are given as fractions of its bounding-box diagonal.
///
/// Reproducibility: every random draw comes from a stream derived from (seed, stream, item)
/// (core/random.h), so the same seed gives the same points on any number of threads.
///
/// JSON (an object; unknown keys are errors naming the key):
///   {"kind": "uniform"}                                   area-uniform samples (gt/sampling.h)
///   {"kind": "scan", "views": 6, "distance": 1.5, "ray_noise": 0.001, "depth_noise": 1.0,
///    "grazing_start_deg": 60, "grazing_max_deg": 80, "rotation_deg": 0, "translation": 0,
///    "viewpoints": [[x, y, z], ...]}
///   {"kind": "outliers", "fraction": 0.05, "mode": "uniform" | "near", "near_distance": 0.02}
///   {"kind": "density", "mode": "axis" | "patches", "ratio": 10, "axis": 0, "patches": 8, "patch_radius": 0.1}
///   {"kind": "holes", "count": 5, "radius": 0.05}
/// and any kind but outliers may carry `"outliers": {...}` (the outlier parameters) to combine
/// the two; the experiment's Gaussian noise level is added on top by the caller.

#include "core/types.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace rfeps::acquisition {

/// A virtual range scanner (a pinhole camera per view, first hit only).
struct ScanParams {
  /// Viewpoints: `views` directions spread evenly on the sphere (a Fibonacci lattice; the first
  /// looks from +z), unless `viewpoints` gives them (directions from the bounding-box centre).
  int views = 6;
  std::vector<Eigen::Vector3d> viewpoints;
  /// Distance of the sensors from the bounding-box centre, in diagonals (> 0.5: outside the part).
  double distance = 1.5;
  /// Noise along the ray: standard deviation, in diagonals, at the reference depth (`distance`)
  /// and normal incidence. It grows with depth as (depth / reference)^depth_noise (1: linear; 2:
  /// triangulation scanners) and with the incidence angle as 1 / cos(angle), capped at the angle
  /// grazing_max_deg.
  double ray_noise = 0.001;
  double depth_noise = 1.0;
  /// Dropout: a hit seen at an incidence angle above grazing_start_deg is dropped with a
  /// probability rising linearly to 1 at grazing_max_deg.
  double grazing_start_deg = 60.0;
  double grazing_max_deg = 80.0;
  /// Misregistration: each view's points are moved by a random rigid motion, a rotation about a
  /// random axis through the bounding-box centre with Gaussian angle (sigma in degrees) and a
  /// Gaussian translation (sigma per axis, in diagonals). 0 = perfectly registered.
  double rotation_deg = 0.0;
  double translation = 0.0;
};

/// Outliers replacing a fraction of the points.
struct OutlierParams {
  double fraction = 0.05;  ///< share of the n points that are outliers, in [0, 1)
  /// "uniform": anywhere in the bounding box enlarged by 5% of its diagonal on every side;
  /// "near": a surface sample moved along a random direction by a distance uniform in
  /// (0, near_distance] diagonals (stray points close to the part).
  std::string mode = "uniform";
  double near_distance = 0.02;
};

/// Non-uniform density: samples drawn with a weight whose maximum is `ratio` times its minimum.
struct DensityParams {
  /// "axis": the weight grows linearly along the bounding box's axis `axis` (0 x, 1 y, 2 z) from 1
  /// to `ratio`; "patches": 1 inside `patches` random balls of radius patch_radius diagonals
  /// centred on the surface, 1 / ratio elsewhere.
  std::string mode = "axis";
  double ratio = 10.0;
  int axis = 0;
  int patches = 8;
  double patch_radius = 0.1;
};

/// Missing regions: no points within `radius` diagonals (Euclidean, about geodesic for small
/// radii) of `count` random surface points.
struct HoleParams {
  int count = 5;
  double radius = 0.05;
};

struct AcquisitionSpec {
  std::string kind = "uniform";  ///< uniform, scan, outliers, density, holes
  ScanParams scan;
  DensityParams density;
  HoleParams holes;
  bool has_outliers = false;  ///< kind "outliers", or an "outliers" object with another kind
  OutlierParams outliers;
};

/// Parses the JSON form of the file comment; `path` names it in errors (InvalidInputError).
AcquisitionSpec parse_acquisition(const nlohmann::json& j, const std::string& path);
/// The spec as JSON with every parameter of its kind (what enters a case hash).
nlohmann::json to_json(const AcquisitionSpec& spec);

struct AcquiredCloud {
  /// Positions and normals: the exact normal of the face each point came from (for a scan, of the
  /// face the ray hit, before noise and misregistration); outliers get a random unit normal.
  PointCloud cloud;
  std::vector<int> view;          ///< scan: the view that saw each point; -1 otherwise (and for outliers)
  Points sensor;                  ///< scan: unit direction from each point towards its sensor; empty otherwise
  std::vector<std::uint8_t> outlier;  ///< 1 for the outliers
  nlohmann::json stats = nlohmann::json::object();  ///< per kind: rays, hits, dropped, per-view counts, ...
};

/// `n` points of `mesh` acquired as `spec` says, seeded by `seed`. Throws InvalidInputError for
/// an empty mesh, n = 0, or a scan that sees nothing.
AcquiredCloud acquire(const TriangleMesh& mesh, std::size_t n, const AcquisitionSpec& spec, std::uint64_t seed);

}  // namespace rfeps::acquisition
