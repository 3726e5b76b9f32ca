#include "acquisition/acquisition.h"

#include "core/errors.h"
#include "core/random.h"
#include "gt/sampling.h"
#include "render/raycast.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

namespace rfeps::acquisition {

using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Streams of the random draws (core/random.h derive_seed).
enum Stream : std::uint64_t {
  kRayDrop = 11, kRayNoise = 12, kRayPick = 13, kViewMotion = 14,
  kOutlierPos = 21, kOutlierNormal = 22, kOutlierSurface = 23,
  kDensityRound = 31, kDensityAccept = 32, kPatchCentres = 33,
  kHoleRound = 41, kHoleCentres = 42, kUniform = 51,
};

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw InvalidInputError(path + ": " + what); }

double number(const json& j, const char* key, const std::string& path, double lo, double hi, bool lo_open = false) {
  const json& v = j[key];
  if (!v.is_number()) fail(path + "." + key, "must be a number, got " + v.dump());
  const double x = v.get<double>();
  if (!(lo_open ? x > lo : x >= lo) || !(x <= hi))
    fail(path + "." + key, std::to_string(x) + " is outside " + (lo_open ? "(" : "[") + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

int integer(const json& j, const char* key, const std::string& path, int lo, int hi) {
  const json& v = j[key];
  if (!v.is_number_integer()) fail(path + "." + key, "must be an integer, got " + v.dump());
  const long long x = v.get<long long>();
  if (x < lo || x > hi) fail(path + "." + key, std::to_string(x) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(x);
}

std::string choice(const json& j, const char* key, const std::string& path, const std::vector<std::string>& allowed) {
  const json& v = j[key];
  if (!v.is_string()) fail(path + "." + key, "must be a string");
  const std::string s = v.get<std::string>();
  if (std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    fail(path + "." + key, "'" + s + "' is not one of " + list);
  }
  return s;
}

void only(const json& j, const std::string& path, const std::set<std::string>& keys) {
  for (const auto& [k, v] : j.items())
    if (!keys.count(k)) {
      std::string list;
      for (const auto& a : keys) list += (list.empty() ? "" : ", ") + a;
      fail(path + "." + k, "unknown key (known here: " + list + ")");
    }
}

OutlierParams parse_outliers(const json& j, const std::string& path, bool with_kind) {
  if (!j.is_object()) fail(path, "must be an object");
  std::set<std::string> keys = {"fraction", "mode", "near_distance"};
  if (with_kind) keys.insert("kind");
  only(j, path, keys);
  OutlierParams o;
  if (j.contains("fraction")) o.fraction = number(j, "fraction", path, 0.0, 0.95);
  if (j.contains("mode")) o.mode = choice(j, "mode", path, {"uniform", "near"});
  if (j.contains("near_distance")) o.near_distance = number(j, "near_distance", path, 0.0, 1.0, true);
  return o;
}

struct Frame {
  Eigen::Vector3d lo, hi, centre;
  double diag = 0;
};

Frame frame_of(const TriangleMesh& mesh) {
  Frame f;
  f.lo = mesh.V.colwise().minCoeff().transpose();
  f.hi = mesh.V.colwise().maxCoeff().transpose();
  f.centre = 0.5 * (f.lo + f.hi);
  f.diag = (f.hi - f.lo).norm();
  return f;
}

double normal01(SplitMix64& g) {
  // Box-Muller from two uniforms (0, 1].
  const double a = 1.0 - g.uniform(), b = g.uniform();
  return std::sqrt(-2.0 * std::log(a)) * std::cos(2.0 * kPi * b);
}

Eigen::Vector3d random_unit(SplitMix64& g) {
  const double z = 2.0 * g.uniform() - 1.0, phi = 2.0 * kPi * g.uniform();
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

Eigen::Vector3d face_normal(const TriangleMesh& m, int f) {
  const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double len = n.norm();
  return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::UnitZ();
}

// n samples drawn area-uniformly and kept where accept(p, rng) says so, in rounds of fresh
// samples (seeded per round), then the first n kept (in draw order).
template <class Accept>
gt::SurfaceSamples rejection_sample(const TriangleMesh& mesh, std::size_t n, std::uint64_t seed, std::uint64_t stream,
                                    double expected_acceptance, Accept accept, json& stats) {
  gt::SurfaceSamples out;
  out.P.resize(static_cast<Eigen::Index>(n), 3);
  out.N.resize(static_cast<Eigen::Index>(n), 3);
  out.face.resize(n);
  std::size_t have = 0, drawn = 0;
  for (std::uint64_t round = 0; have < n; ++round) {
    if (round > 60) throw InvalidInputError("acquisition: the sampler keeps too few points (acceptance too low)");
    const std::size_t want = n - have;
    const std::size_t batch = std::max<std::size_t>(1000, static_cast<std::size_t>(1.2 * static_cast<double>(want) /
                                                                                    std::max(1e-3, expected_acceptance)));
    const gt::SurfaceSamples s = gt::sample_surface(mesh, batch, derive_seed(seed, stream, round));
    for (std::size_t i = 0; i < batch && have < n; ++i) {
      SplitMix64 g(derive_seed(seed, stream + 1000, drawn + i));
      if (!accept(Eigen::Vector3d(s.P.row(static_cast<Eigen::Index>(i))), g)) continue;
      out.P.row(static_cast<Eigen::Index>(have)) = s.P.row(static_cast<Eigen::Index>(i));
      out.N.row(static_cast<Eigen::Index>(have)) = s.N.row(static_cast<Eigen::Index>(i));
      out.face[have] = s.face[i];
      ++have;
    }
    drawn += batch;
  }
  stats["drawn"] = drawn;
  return out;
}

// Surface points that act as centres (patches, holes).
Points surface_centres(const TriangleMesh& mesh, int count, std::uint64_t seed, std::uint64_t stream) {
  return gt::sample_surface(mesh, static_cast<std::size_t>(count), derive_seed(seed, stream)).P;
}

double min_distance(const Eigen::Vector3d& p, const Points& C) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < C.rows(); ++i) best = std::min(best, (Eigen::Vector3d(C.row(i)) - p).norm());
  return best;
}

// Fibonacci lattice: `k` directions evenly on the sphere, the first towards +z.
std::vector<Eigen::Vector3d> sphere_directions(int k) {
  std::vector<Eigen::Vector3d> d;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < k; ++i) {
    const double z = k == 1 ? 1.0 : 1.0 - 2.0 * (i + 0.5) / k;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    d.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return d;
}

struct ScanHit {
  Eigen::Vector3d p, n, sensor_dir;
  int view = 0;
  std::uint64_t key = 0;  // random priority for the final subsampling
};

// One pass of the scanner at `res` x `res` rays per view; the kept hits (after dropout, noise and
// misregistration).
std::vector<ScanHit> scan_pass(const TriangleMesh& mesh, const render::RayCaster& caster, const ScanParams& sp, const Frame& fr,
                               int res, std::uint64_t seed, json* stats) {
  const std::vector<Eigen::Vector3d> dirs = sp.viewpoints.empty() ? sphere_directions(sp.views) : sp.viewpoints;
  const int K = static_cast<int>(dirs.size());
  const double L = sp.distance * fr.diag;
  const double half = std::asin(std::min(0.999, 0.5 * fr.diag / L));  // the bounding sphere fills the view
  const double span = std::tan(half);
  const std::size_t per_view = static_cast<std::size_t>(res) * static_cast<std::size_t>(res);
  Points O(static_cast<Eigen::Index>(per_view * K), 3), D(static_cast<Eigen::Index>(per_view * K), 3);
  std::vector<Eigen::Vector3d> eye(K);
  for (int k = 0; k < K; ++k) {
    const Eigen::Vector3d w = dirs[k].normalized();  // from the centre towards the sensor
    eye[k] = fr.centre + L * w;
    const Eigen::Vector3d helper = std::abs(w.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d right = helper.cross(w).normalized(), up = w.cross(right);
    for (int y = 0; y < res; ++y)
      for (int x = 0; x < res; ++x) {
        const double sx = span * (2.0 * (x + 0.5) / res - 1.0), sy = span * (2.0 * (y + 0.5) / res - 1.0);
        const Eigen::Index i = static_cast<Eigen::Index>(per_view * k + static_cast<std::size_t>(y) * res + x);
        O.row(i) = eye[k].transpose();
        D.row(i) = (-w + sx * right + sy * up).normalized().transpose();
      }
  }
  const render::RayHits h = caster.first_hits(O, D);
  // Per-view rigid misregistration about the bounding-box centre.
  std::vector<Eigen::Matrix3d> R(K, Eigen::Matrix3d::Identity());
  std::vector<Eigen::Vector3d> T(K, Eigen::Vector3d::Zero());
  for (int k = 0; k < K; ++k) {
    SplitMix64 g(derive_seed(seed, kViewMotion, static_cast<std::uint64_t>(k)));
    const Eigen::Vector3d axis = random_unit(g);
    const double angle = sp.rotation_deg * kPi / 180.0 * normal01(g);
    R[k] = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    T[k] = sp.translation * fr.diag * Eigen::Vector3d(normal01(g), normal01(g), normal01(g));
  }
  const double cos_max = std::cos(sp.grazing_max_deg * kPi / 180.0);
  const double start = sp.grazing_start_deg, width = std::max(1e-9, sp.grazing_max_deg - sp.grazing_start_deg);
  std::vector<ScanHit> out;
  std::vector<std::size_t> seen(K, 0), kept(K, 0);
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < h.face.size(); ++i) {
    const int f = h.face[i];
    if (f < 0) continue;
    const int k = static_cast<int>(i / per_view);
    ++seen[k];
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const Eigen::Vector3d p = a + h.u[i] * (b - a) + h.v[i] * (c - a);  // exactly on the face (double)
    const Eigen::Vector3d n = face_normal(mesh, f);
    const Eigen::Vector3d d = D.row(static_cast<Eigen::Index>(i)).transpose();
    const double cosang = std::min(1.0, std::abs(n.dot(d)));
    const double angle = std::acos(cosang) * 180.0 / kPi;
    SplitMix64 gd(derive_seed(seed, kRayDrop, i));
    if (angle >= sp.grazing_max_deg || (angle > start && gd.uniform() < (angle - start) / width)) {
      ++dropped;
      continue;
    }
    ScanHit s;
    const double depth = (p - eye[k]).norm();
    const double sigma = sp.ray_noise * fr.diag * std::pow(depth / L, sp.depth_noise) / std::max(cosang, cos_max);
    SplitMix64 gn(derive_seed(seed, kRayNoise, i));
    s.p = p + (sigma > 0 ? sigma * normal01(gn) : 0.0) * d;
    s.p = fr.centre + R[k] * (s.p - fr.centre) + T[k];
    s.n = R[k] * n;  // the face's own orientation (outward for a closed, outward-oriented mesh)
    s.sensor_dir = (R[k] * (-d)).normalized();
    s.view = k;
    s.key = derive_seed(seed, kRayPick, i);
    ++kept[k];
    out.push_back(s);
  }
  if (stats) {
    (*stats)["views"] = K;
    (*stats)["rays_per_view"] = per_view;
    (*stats)["resolution"] = res;
    (*stats)["hits"] = std::accumulate(seen.begin(), seen.end(), std::size_t(0));
    (*stats)["dropped_grazing"] = dropped;
    (*stats)["kept_per_view"] = kept;
  }
  return out;
}

AcquiredCloud scan(const TriangleMesh& mesh, std::size_t n, const ScanParams& sp, std::uint64_t seed) {
  const Frame fr = frame_of(mesh);
  const std::size_t K = sp.viewpoints.empty() ? static_cast<std::size_t>(sp.views) : sp.viewpoints.size();
  // A pilot pass at 64 x 64 rays a view estimates the kept share, so that one full pass gives a
  // little more than n hits; then n of them are kept by random priority.
  const int pilot = 64;
  // Vertices relative to the first one (as the records of results/acquisition_* were made).
  const render::RayCaster caster(mesh, mesh.V.row(0).transpose());
  const std::vector<ScanHit> p0 = scan_pass(mesh, caster, sp, fr, pilot, seed ^ 0x70696c6f74ULL, nullptr);
  if (p0.empty()) throw InvalidInputError("acquisition: the scan sees nothing of the mesh (check viewpoints and distance)");
  const double per_ray = static_cast<double>(p0.size()) / (static_cast<double>(K) * pilot * pilot);
  int res = static_cast<int>(std::ceil(std::sqrt(1.15 * static_cast<double>(n) / (static_cast<double>(K) * per_ray))));
  json stats;
  std::vector<ScanHit> hits;
  for (int attempt = 0; attempt < 4; ++attempt) {
    stats = json::object();
    hits = scan_pass(mesh, caster, sp, fr, res, seed, &stats);
    if (hits.size() >= n) break;
    res = static_cast<int>(std::ceil(res * std::sqrt(1.2 * static_cast<double>(n) / std::max<double>(1.0, static_cast<double>(hits.size())))));
  }
  if (hits.size() < n)
    throw InvalidInputError("acquisition: the scan kept " + std::to_string(hits.size()) + " points, fewer than the " +
                            std::to_string(n) + " asked for");
  std::nth_element(hits.begin(), hits.begin() + static_cast<std::ptrdiff_t>(n), hits.end(),
                   [](const ScanHit& a, const ScanHit& b) { return a.key < b.key; });
  hits.resize(n);
  std::sort(hits.begin(), hits.end(), [](const ScanHit& a, const ScanHit& b) {
    return a.view != b.view ? a.view < b.view : a.key < b.key;
  });
  AcquiredCloud a;
  a.cloud.P.resize(static_cast<Eigen::Index>(n), 3);
  a.cloud.N.resize(static_cast<Eigen::Index>(n), 3);
  a.sensor.resize(static_cast<Eigen::Index>(n), 3);
  a.view.resize(n);
  std::vector<std::size_t> per_view(K, 0);
  for (std::size_t i = 0; i < n; ++i) {
    a.cloud.P.row(static_cast<Eigen::Index>(i)) = hits[i].p.transpose();
    a.cloud.N.row(static_cast<Eigen::Index>(i)) = hits[i].n.transpose();
    a.sensor.row(static_cast<Eigen::Index>(i)) = hits[i].sensor_dir.transpose();
    a.view[i] = hits[i].view;
    ++per_view[static_cast<std::size_t>(hits[i].view)];
  }
  stats["points_per_view"] = per_view;
  a.stats["scan"] = stats;
  return a;
}

void add_outliers(AcquiredCloud& a, const TriangleMesh& mesh, const OutlierParams& o, std::size_t n_outliers,
                  std::uint64_t seed) {
  const Frame fr = frame_of(mesh);
  const Eigen::Index n0 = a.cloud.P.rows(), m = static_cast<Eigen::Index>(n_outliers);
  a.cloud.P.conservativeResize(n0 + m, 3);
  a.cloud.N.conservativeResize(n0 + m, 3);
  if (a.sensor.rows() > 0) {
    a.sensor.conservativeResize(n0 + m, 3);
    a.sensor.bottomRows(m).setZero();
  }
  gt::SurfaceSamples near;
  if (o.mode == "near") near = gt::sample_surface(mesh, std::max<std::size_t>(1, n_outliers), derive_seed(seed, kOutlierSurface));
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(0.05 * fr.diag);
  const Eigen::Vector3d lo = fr.lo - margin, ext = fr.hi - fr.lo + 2 * margin;
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < m; ++i) {
    SplitMix64 g(derive_seed(seed, kOutlierPos, static_cast<std::uint64_t>(i)));
    Eigen::Vector3d p;
    if (o.mode == "uniform") {
      p = lo + Eigen::Vector3d(g.uniform() * ext.x(), g.uniform() * ext.y(), g.uniform() * ext.z());
    } else {
      const double r = o.near_distance * fr.diag * (1.0 - g.uniform());  // (0, near_distance]
      p = Eigen::Vector3d(near.P.row(i)) + r * random_unit(g);
    }
    SplitMix64 gn(derive_seed(seed, kOutlierNormal, static_cast<std::uint64_t>(i)));
    a.cloud.P.row(n0 + i) = p.transpose();
    a.cloud.N.row(n0 + i) = random_unit(gn).transpose();
  }
  a.view.resize(static_cast<std::size_t>(n0 + m), -1);
  a.outlier.resize(static_cast<std::size_t>(n0), 0);
  a.outlier.resize(static_cast<std::size_t>(n0 + m), 1);
  a.stats["outliers"] = {{"count", n_outliers}, {"mode", o.mode}};
}

AcquiredCloud from_samples(gt::SurfaceSamples&& s) {
  AcquiredCloud a;
  a.cloud.P = std::move(s.P);
  a.cloud.N = std::move(s.N);
  a.view.assign(static_cast<std::size_t>(a.cloud.P.rows()), -1);
  return a;
}

}  // namespace

AcquisitionSpec parse_acquisition(const json& j, const std::string& path) {
  if (!j.is_object()) fail(path, "must be an object with a \"kind\"");
  if (!j.contains("kind")) fail(path + ".kind", "required: uniform, scan, outliers, density or holes");
  AcquisitionSpec s;
  s.kind = choice(j, "kind", path, {"uniform", "scan", "outliers", "density", "holes"});
  const auto combined = [&](std::set<std::string> keys) {
    keys.insert("kind");
    keys.insert("outliers");
    only(j, path, keys);
    if (j.contains("outliers")) {
      s.has_outliers = true;
      s.outliers = parse_outliers(j["outliers"], path + ".outliers", false);
    }
  };
  if (s.kind == "uniform") {
    combined({});
  } else if (s.kind == "outliers") {
    s.has_outliers = true;
    s.outliers = parse_outliers(j, path, true);
  } else if (s.kind == "scan") {
    combined({"views", "viewpoints", "distance", "ray_noise", "depth_noise", "grazing_start_deg", "grazing_max_deg",
              "rotation_deg", "translation"});
    ScanParams& p = s.scan;
    if (j.contains("views")) p.views = integer(j, "views", path, 1, 1000);
    if (j.contains("viewpoints")) {
      const json& v = j["viewpoints"];
      if (!v.is_array() || v.empty()) fail(path + ".viewpoints", "must be a non-empty list of [x, y, z] directions");
      for (std::size_t i = 0; i < v.size(); ++i) {
        const std::string at = path + ".viewpoints[" + std::to_string(i) + "]";
        if (!v[i].is_array() || v[i].size() != 3 || !v[i][0].is_number() || !v[i][1].is_number() || !v[i][2].is_number())
          fail(at, "must be [x, y, z]");
        const Eigen::Vector3d d(v[i][0].get<double>(), v[i][1].get<double>(), v[i][2].get<double>());
        if (!(d.norm() > 0) || !d.allFinite()) fail(at, "must be a non-zero direction");
        p.viewpoints.push_back(d.normalized());
      }
      if (j.contains("views") && p.views != static_cast<int>(p.viewpoints.size()))
        fail(path + ".views", "differs from the number of viewpoints");
      p.views = static_cast<int>(p.viewpoints.size());
    }
    if (j.contains("distance")) p.distance = number(j, "distance", path, 0.5, 100.0, true);
    if (j.contains("ray_noise")) p.ray_noise = number(j, "ray_noise", path, 0.0, 0.1);
    if (j.contains("depth_noise")) p.depth_noise = number(j, "depth_noise", path, 0.0, 4.0);
    if (j.contains("grazing_start_deg")) p.grazing_start_deg = number(j, "grazing_start_deg", path, 0.0, 90.0);
    if (j.contains("grazing_max_deg")) p.grazing_max_deg = number(j, "grazing_max_deg", path, 0.0, 90.0);
    if (p.grazing_max_deg < p.grazing_start_deg) fail(path + ".grazing_max_deg", "must be >= grazing_start_deg");
    if (j.contains("rotation_deg")) p.rotation_deg = number(j, "rotation_deg", path, 0.0, 45.0);
    if (j.contains("translation")) p.translation = number(j, "translation", path, 0.0, 0.5);
  } else if (s.kind == "density") {
    combined({"mode", "ratio", "axis", "patches", "patch_radius"});
    DensityParams& p = s.density;
    if (j.contains("mode")) p.mode = choice(j, "mode", path, {"axis", "patches"});
    if (j.contains("ratio")) p.ratio = number(j, "ratio", path, 1.0, 1000.0);
    if (j.contains("axis")) p.axis = integer(j, "axis", path, 0, 2);
    if (j.contains("patches")) p.patches = integer(j, "patches", path, 1, 10000);
    if (j.contains("patch_radius")) p.patch_radius = number(j, "patch_radius", path, 0.0, 1.0, true);
  } else {  // holes
    combined({"count", "radius"});
    if (j.contains("count")) s.holes.count = integer(j, "count", path, 1, 10000);
    if (j.contains("radius")) s.holes.radius = number(j, "radius", path, 0.0, 1.0, true);
  }
  return s;
}

json to_json(const AcquisitionSpec& s) {
  json j = {{"kind", s.kind}};
  if (s.kind == "scan") {
    const ScanParams& p = s.scan;
    j.update({{"views", p.views}, {"distance", p.distance}, {"ray_noise", p.ray_noise}, {"depth_noise", p.depth_noise},
              {"grazing_start_deg", p.grazing_start_deg}, {"grazing_max_deg", p.grazing_max_deg},
              {"rotation_deg", p.rotation_deg}, {"translation", p.translation}});
    if (!p.viewpoints.empty()) {
      j["viewpoints"] = json::array();
      for (const auto& d : p.viewpoints) j["viewpoints"].push_back({d.x(), d.y(), d.z()});
    }
  } else if (s.kind == "density") {
    j.update({{"mode", s.density.mode}, {"ratio", s.density.ratio}});
    if (s.density.mode == "axis") j["axis"] = s.density.axis;
    else j.update({{"patches", s.density.patches}, {"patch_radius", s.density.patch_radius}});
  } else if (s.kind == "holes") {
    j.update({{"count", s.holes.count}, {"radius", s.holes.radius}});
  }
  if (s.has_outliers) {
    const json o = {{"fraction", s.outliers.fraction}, {"mode", s.outliers.mode}, {"near_distance", s.outliers.near_distance}};
    if (s.kind == "outliers") j.update(o);
    else j["outliers"] = o;
  }
  return j;
}

AcquiredCloud acquire(const TriangleMesh& mesh, std::size_t n, const AcquisitionSpec& spec, std::uint64_t seed) {
  if (mesh.F.rows() == 0) throw InvalidInputError("acquisition: empty mesh");
  if (n == 0) throw InvalidInputError("acquisition: n must be at least 1");
  const std::size_t n_out = spec.has_outliers ? static_cast<std::size_t>(std::llround(spec.outliers.fraction * static_cast<double>(n))) : 0;
  const std::size_t n_in = n - std::min(n, n_out);
  const Frame fr = frame_of(mesh);
  AcquiredCloud a;
  if (spec.kind == "scan") {
    a = scan(mesh, n_in, spec.scan, seed);
  } else if (spec.kind == "density") {
    const DensityParams& p = spec.density;
    json st;
    if (p.mode == "axis") {
      const double lo = fr.lo(p.axis), len = std::max(1e-300, fr.hi(p.axis) - fr.lo(p.axis));
      const auto accept = [&](const Eigen::Vector3d& q, SplitMix64& g) {
        const double t = std::clamp((q(p.axis) - lo) / len, 0.0, 1.0);
        return g.uniform() * p.ratio < 1.0 + (p.ratio - 1.0) * t;
      };
      a = from_samples(rejection_sample(mesh, n_in, seed, kDensityRound, 0.5 * (1.0 + p.ratio) / p.ratio, accept, st));
    } else {
      const Points C = surface_centres(mesh, p.patches, seed, kPatchCentres);
      const double r = p.patch_radius * fr.diag;
      const auto accept = [&](const Eigen::Vector3d& q, SplitMix64& g) {
        return min_distance(q, C) <= r || g.uniform() * p.ratio < 1.0;
      };
      a = from_samples(rejection_sample(mesh, n_in, seed, kDensityRound, 0.3, accept, st));
    }
    a.stats["density"] = st;
  } else if (spec.kind == "holes") {
    const Points C = surface_centres(mesh, spec.holes.count, seed, kHoleCentres);
    const double r = spec.holes.radius * fr.diag;
    json st;
    a = from_samples(rejection_sample(mesh, n_in, seed, kHoleRound, 0.8,
                                      [&](const Eigen::Vector3d& q, SplitMix64&) { return min_distance(q, C) > r; }, st));
    st["centres"] = json::array();
    for (Eigen::Index i = 0; i < C.rows(); ++i) st["centres"].push_back({C(i, 0), C(i, 1), C(i, 2)});
    a.stats["holes"] = st;
  } else {  // uniform, outliers
    a = from_samples(gt::sample_surface(mesh, n_in, derive_seed(seed, kUniform)));
  }
  a.outlier.assign(static_cast<std::size_t>(a.cloud.P.rows()), 0);
  if (n_out > 0) add_outliers(a, mesh, spec.outliers, n_out, seed);
  a.stats["kind"] = spec.kind;
  a.stats["points"] = a.cloud.P.rows();
  return a;
}

}  // namespace rfeps::acquisition
