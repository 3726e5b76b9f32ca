#include "eval/metrics.h"

#include "core/errors.h"
#include "core/knn.h"
#include "core/log.h"
#include "core/mesh_topology.h"
#include "core/stopwatch.h"
#include "eval/closest_point.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

namespace rfeps::eval {

DistanceMode parse_distance_mode(const std::string& s) {
  if (s == "samples") return DistanceMode::Samples;
  if (s == "surface") return DistanceMode::Surface;
  throw InvalidInputError("unknown distance mode '" + s + "' (expected samples or surface)");
}

std::string to_string(DistanceMode m) { return m == DistanceMode::Surface ? "surface" : "samples"; }

namespace {

void require_positive(double v, const char* name) {
  if (!(v > 0) || !std::isfinite(v))
    throw InvalidInputError(std::string("evaluation.") + name + " must be a finite number > 0, got " +
                            std::to_string(v));
}

}  // namespace

void EvalParams::validate() const {
  if (n_samples < 1) throw InvalidInputError("evaluation.n_samples must be >= 1");
  if (n_samples > (std::size_t(1) << 31))
    throw InvalidInputError("evaluation.n_samples must be <= 2^31, got " + std::to_string(n_samples));
  require_positive(f1_threshold, "f1_threshold");
  require_positive(edge_radius, "edge_radius");
  require_positive(ef1_threshold, "ef1_threshold");
  require_positive(oecd_feature_distance, "oecd_feature_distance");
  require_positive(curve_filter_spacing, "curve_filter_spacing");
  if (!(edge_max_abs_dot > 0 && edge_max_abs_dot <= 1))
    throw InvalidInputError("evaluation.edge_max_abs_dot must be in (0, 1], got " + std::to_string(edge_max_abs_dot));
  if (seed > std::numeric_limits<std::uint64_t>::max() - 2)
    throw InvalidInputError("evaluation.seed must leave room for seed + 2");
  health_params.validate();
}

NearestResult nearest_samples(const Points& from, const KdTree& to) {
  if (to.size() == 0) throw InvalidInputError("nearest_samples: the target set is empty");
  NearestResult r;
  const Eigen::Index n = from.rows();
  r.distance.resize(static_cast<std::size_t>(n));
  r.index.resize(static_cast<std::size_t>(n));
#pragma omp parallel
  {
    std::vector<int> idx;
    std::vector<double> d2;
#pragma omp for schedule(static)
    for (Eigen::Index i = 0; i < n; ++i) {
      to.knn(from.row(i).transpose(), 1, idx, d2);
      r.distance[static_cast<std::size_t>(i)] = std::sqrt(d2[0]);
      r.index[static_cast<std::size_t>(i)] = idx[0];
    }
  }
  return r;
}

namespace {

std::vector<int> edge_samples_with_tree(const Points& P, const Points& N, const KdTree& tree, double radius,
                                        double max_abs_dot) {
  const Eigen::Index n = P.rows();
  std::vector<char> flag(static_cast<std::size_t>(n), 0);
#pragma omp parallel
  {
    std::vector<int> idx;
    std::vector<double> d2;
#pragma omp for schedule(dynamic, 1024)
    for (Eigen::Index i = 0; i < n; ++i) {
      tree.radius(P.row(i).transpose(), radius, idx, d2);
      const Eigen::RowVector3d ni = N.row(i);
      for (int j : idx)
        if (std::abs(ni.dot(N.row(j))) < max_abs_dot) {
          flag[static_cast<std::size_t>(i)] = 1;
          break;
        }
    }
  }
  std::vector<int> out;
  for (Eigen::Index i = 0; i < n; ++i)
    if (flag[static_cast<std::size_t>(i)]) out.push_back(static_cast<int>(i));
  return out;
}

double mean_of_squares(const std::vector<double>& d) {
  double s = 0;
  for (double x : d) s += x * x;
  return s / static_cast<double>(d.size());
}

double fraction_below(const std::vector<double>& d, double t) {
  std::size_t c = 0;
  for (double x : d) c += x < t ? 1 : 0;
  return static_cast<double>(c) / static_cast<double>(d.size());
}

void check_samples(const gt::SurfaceSamples& s, const char* what) {
  if (s.P.rows() == 0) throw InvalidInputError(std::string(what) + ": the sample set is empty");
  if (s.N.rows() != s.P.rows())
    throw InvalidInputError(std::string(what) + ": " + std::to_string(s.N.rows()) + " normals for " +
                            std::to_string(s.P.rows()) + " samples");
  if (!s.P.allFinite()) throw InvalidInputError(std::string(what) + ": NaN or Inf in sample positions");
  if (!s.N.allFinite()) throw InvalidInputError(std::string(what) + ": NaN or Inf in sample normals");
}

/// One surface's samples with the search structures the metrics need.
struct Side {
  const gt::SurfaceSamples* s = nullptr;
  std::unique_ptr<KdTree> tree;       // over s->P
  std::vector<int> edges;             // edge-sample indices
  Points edge_P;                      // their positions
};

Side prepare_side(const gt::SurfaceSamples& s, const EvalParams& p) {
  Side side;
  side.s = &s;
  side.tree = std::make_unique<KdTree>(s.P);
  side.edges = edge_samples_with_tree(s.P, s.N, *side.tree, p.edge_radius, p.edge_max_abs_dot);
  side.edge_P.resize(static_cast<Eigen::Index>(side.edges.size()), 3);
  for (std::size_t k = 0; k < side.edges.size(); ++k) side.edge_P.row(static_cast<Eigen::Index>(k)) = s.P.row(side.edges[k]);
  return side;
}

/// One direction of the CD / F1 / NC pass: distances from `from`'s samples to the other surface
/// and the |cos| between normals.
void one_way(const Side& from, const Side& to, const ClosestPointIndex* to_mesh, DistanceMode mode,
             std::vector<double>& dist, double& nc) {
  const Points& Pf = from.s->P;
  const Points& Nf = from.s->N;
  const Eigen::Index n = Pf.rows();
  std::vector<double> cosines(static_cast<std::size_t>(n));
  if (mode == DistanceMode::Samples) {
    NearestResult nr = nearest_samples(Pf, *to.tree);
    for (Eigen::Index i = 0; i < n; ++i)
      cosines[static_cast<std::size_t>(i)] = std::abs(Nf.row(i).dot(to.s->N.row(nr.index[static_cast<std::size_t>(i)])));
    dist = std::move(nr.distance);
  } else {
    ClosestPoints cp = to_mesh->query_all(Pf, &Nf);  // ties on creases: the best-aligned face
    const Points& FN = to_mesh->face_normals();
    for (Eigen::Index i = 0; i < n; ++i)
      cosines[static_cast<std::size_t>(i)] = std::abs(Nf.row(i).dot(FN.row(cp.face[static_cast<std::size_t>(i)])));
    dist = std::move(cp.distance);
  }
  double s = 0;
  for (double c : cosines) s += c;
  nc = s / static_cast<double>(n);
}

ReconstructionMetrics compare_sides(const Side& g, const Side& r, const EvalParams& p,
                                    const ClosestPointIndex* gt_mesh, const ClosestPointIndex* rec_mesh) {
  ReconstructionMetrics m;
  m.mode = p.mode;
  m.n_samples_gt = static_cast<std::size_t>(g.s->P.rows());
  m.n_samples_rec = static_cast<std::size_t>(r.s->P.rows());

  // CD, F1, NC (METRICS.md "Reconstruction metrics").
  std::vector<double> d_gr, d_rg;
  one_way(g, r, rec_mesh, p.mode, d_gr, m.nc_gt_to_rec);
  one_way(r, g, gt_mesh, p.mode, d_rg, m.nc_rec_to_gt);
  const ChamferF1 c = chamfer_f1(d_gr, d_rg, p.f1_threshold);
  m.cd = c.cd;
  m.cd_gt_to_rec = c.cd_ab;
  m.cd_rec_to_gt = c.cd_ba;
  m.f1 = c.f1;
  m.precision = c.precision;
  m.recall = c.recall;
  m.nc = 0.5 * (m.nc_gt_to_rec + m.nc_rec_to_gt);

  // ECD, EF1 on the edge-sample sets, with the special cases of the published code.
  m.n_edge_samples_gt = g.edges.size();
  m.n_edge_samples_rec = r.edges.size();
  m.no_gt_edge_samples = g.edges.empty();
  m.no_rec_edge_samples = r.edges.empty();
  // (edge_metrics applies the special cases.)
  const EdgeMetrics e = edge_metrics(g.edge_P, r.edge_P, p.ef1_threshold);
  m.ecd = e.ecd;
  m.ecd_gt_to_rec = e.ecd_gt_to_rec;
  m.ecd_rec_to_gt = e.ecd_rec_to_gt;
  m.ef1 = e.ef1;
  m.edge_precision = e.precision;
  m.edge_recall = e.recall;
  return m;
}

}  // namespace

std::vector<int> edge_samples(const Points& P, const Points& N, double radius, double max_abs_dot) {
  if (N.rows() != P.rows())
    throw InvalidInputError("edge_samples: " + std::to_string(N.rows()) + " normals for " +
                            std::to_string(P.rows()) + " points");
  if (P.rows() == 0) return {};
  const KdTree tree(P);
  return edge_samples_with_tree(P, N, tree, radius, max_abs_dot);
}

EdgeMetrics edge_metrics(const Points& gt_edges, const Points& rec_edges, double ef1_threshold) {
  if (!(ef1_threshold > 0)) throw InvalidInputError("edge_metrics: ef1_threshold must be > 0");
  if (!gt_edges.allFinite() || !rec_edges.allFinite()) throw InvalidInputError("edge_metrics: NaN or Inf in edge points");
  EdgeMetrics e;
  e.no_gt_edge_samples = gt_edges.rows() == 0;
  e.no_rec_edge_samples = rec_edges.rows() == 0;
  if (e.no_gt_edge_samples) {  // published special case
    e.ef1 = e.precision = e.recall = 1;
    return e;
  }
  // Published special case: a reconstruction without edge samples gets one point at the origin.
  const Points R = e.no_rec_edge_samples ? Points(Points::Zero(1, 3)) : rec_edges;
  const KdTree gt_tree(gt_edges), rec_tree(R);
  const ChamferF1 c =
      chamfer_f1(nearest_samples(gt_edges, rec_tree).distance, nearest_samples(R, gt_tree).distance, ef1_threshold);
  e.ecd = c.cd;
  e.ecd_gt_to_rec = c.cd_ab;
  e.ecd_rec_to_gt = c.cd_ba;
  e.ef1 = c.f1;
  e.precision = c.precision;
  e.recall = c.recall;
  return e;
}

ChamferF1 chamfer_f1(const std::vector<double>& d_ab, const std::vector<double>& d_ba, double threshold) {
  if (d_ab.empty() || d_ba.empty()) throw InvalidInputError("chamfer_f1: empty distance list");
  ChamferF1 c;
  c.cd_ab = mean_of_squares(d_ab);
  c.cd_ba = mean_of_squares(d_ba);
  c.cd = c.cd_ab + c.cd_ba;
  c.recall = fraction_below(d_ab, threshold);
  c.precision = fraction_below(d_ba, threshold);
  c.f1 = c.precision + c.recall > 0 ? 2 * c.precision * c.recall / (c.precision + c.recall) : 0.0;
  return c;
}

ReconstructionMetrics compare_samples(const gt::SurfaceSamples& gt, const gt::SurfaceSamples& rec,
                                      const EvalParams& params, const ClosestPointIndex* gt_mesh,
                                      const ClosestPointIndex* rec_mesh) {
  params.validate();
  check_samples(gt, "GT samples");
  check_samples(rec, "reconstruction samples");
  if (params.mode == DistanceMode::Surface && (!gt_mesh || !rec_mesh))
    throw InvalidInputError("compare_samples: the surface distance mode needs both mesh indices");
  const Side g = prepare_side(gt, params);
  const Side r = prepare_side(rec, params);
  return compare_sides(g, r, params, gt_mesh, rec_mesh);
}

double distance_to_curves_brute_force(const Eigen::Vector3d& q, const FeatureCurves& curves) {
  double best = std::numeric_limits<double>::infinity();
  for (const Points& c : curves.curves) {
    if (c.rows() == 1) best = std::min(best, (q - c.row(0).transpose()).norm());
    for (Eigen::Index k = 0; k + 1 < c.rows(); ++k) {
      double t;
      const Eigen::Vector3d p = closest_point_on_segment(q, c.row(k).transpose(), c.row(k + 1).transpose(), t);
      best = std::min(best, (q - p).norm());
    }
  }
  return best;
}

std::vector<double> distances_to_curves(const Points& P, const FeatureCurves& curves, double max_distance,
                                        double filter_spacing) {
  if (!(max_distance > 0) || !(filter_spacing > 0))
    throw InvalidInputError("distances_to_curves: max_distance and filter_spacing must be > 0");
  if (!P.allFinite()) throw InvalidInputError("distances_to_curves: NaN or Inf in the points");
  const double inf = std::numeric_limits<double>::infinity();
  // Segments, and points along each one at most filter_spacing apart (both ends included), each
  // tagged with its segment. Every point of a segment is within filter_spacing / 2 of one of its
  // own resampled points, so the segment realizing a distance d < max_distance has a resampled
  // point within max_distance + filter_spacing of the query.
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> segments;
  std::vector<Eigen::Vector3d> samples;
  std::vector<int> segment_of;
  for (std::size_t ci = 0; ci < curves.curves.size(); ++ci) {
    const Points& c = curves.curves[ci];
    if (!c.allFinite()) throw InvalidInputError("distances_to_curves: NaN or Inf in curve " + std::to_string(ci));
    const Eigen::Index nseg = std::max<Eigen::Index>(c.rows() - 1, c.rows() == 1 ? 1 : 0);
    for (Eigen::Index k = 0; k < nseg; ++k) {
      const Eigen::Vector3d a = c.row(k).transpose();
      const Eigen::Vector3d b = c.row(std::min(k + 1, c.rows() - 1)).transpose();
      const int id = static_cast<int>(segments.size());
      segments.emplace_back(a, b);
      const auto m = static_cast<long>(std::max(1.0, std::ceil((b - a).norm() / filter_spacing)));
      for (long t = 0; t <= m; ++t) {
        samples.push_back(a + (b - a) * (static_cast<double>(t) / static_cast<double>(m)));
        segment_of.push_back(id);
      }
    }
  }
  std::vector<double> out(static_cast<std::size_t>(P.rows()), inf);
  if (samples.empty()) return out;
  Points S(static_cast<Eigen::Index>(samples.size()), 3);
  for (std::size_t i = 0; i < samples.size(); ++i) S.row(static_cast<Eigen::Index>(i)) = samples[i].transpose();
  const KdTree tree(S);
  const double r = max_distance + filter_spacing;
#pragma omp parallel
  {
    std::vector<int> idx, cand;
    std::vector<double> d2;
#pragma omp for schedule(dynamic, 1024)
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
      const Eigen::Vector3d q = P.row(i).transpose();
      if (tree.radius(q, r, idx, d2) == 0) continue;
      cand.clear();
      for (int j : idx) cand.push_back(segment_of[static_cast<std::size_t>(j)]);
      std::sort(cand.begin(), cand.end());
      cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
      double best = inf;
      for (int s : cand) {
        double t;
        const auto& seg = segments[static_cast<std::size_t>(s)];
        best = std::min(best, (q - closest_point_on_segment(q, seg.first, seg.second, t)).norm());
      }
      if (best < max_distance) out[static_cast<std::size_t>(i)] = best;
    }
  }
  return out;
}

ConsolidationMetrics consolidation_metrics(const Points& P, const ClosestPointIndex& gt_mesh,
                                           const FeatureCurves* curves, const EvalParams& params) {
  params.validate();
  if (P.rows() == 0) throw InvalidInputError("points: the point set is empty");
  if (!P.allFinite()) throw InvalidInputError("points: NaN or Inf in point coordinates");
  ConsolidationMetrics m;
  m.squared = params.ocd_squared;
  m.n_points = static_cast<std::size_t>(P.rows());
  const std::vector<double> d = gt_mesh.distances(P);
  auto value = [&](double x) { return params.ocd_squared ? x * x : x; };
  double s = 0;
  for (double x : d) s += value(x);
  m.ocd = s / static_cast<double>(d.size());
  if (curves) {
    m.features_given = true;
    const std::vector<double> dc =
        distances_to_curves(P, *curves, params.oecd_feature_distance, params.curve_filter_spacing);
    double se = 0;
    for (std::size_t i = 0; i < d.size(); ++i)
      if (dc[i] < params.oecd_feature_distance) {
        se += value(d[i]);
        ++m.n_oecd_points;
      }
    if (m.n_oecd_points > 0) m.oecd = se / static_cast<double>(m.n_oecd_points);
  }
  return m;
}

GtTopology gt_topology(const TriangleMesh& G, const gt::SurfaceSamples& gs, double merge_distance) {
  GtTopology t;
  std::vector<int> comp;
  const MeshTopology mt = analyze_topology(G.F, G.V.rows(), &comp);
  t.closed_manifold = mt.closed() && mt.manifold() && mt.consistently_oriented();
  t.genus = t.closed_manifold ? mt.genus() : std::nullopt;
  t.components = mt.edge_components;
  t.resolved_components = t.components;
  t.merge_distance = merge_distance;
  if (t.components <= 1 || gs.face.size() != static_cast<std::size_t>(gs.P.rows())) return t;
  const KdTree tree(gs.P);
  UnionFind uf(t.components);
  std::vector<int> idx;
  std::vector<double> d2;
  for (Eigen::Index i = 0; i < gs.P.rows(); ++i) {
    const int ci = comp[static_cast<std::size_t>(gs.face[static_cast<std::size_t>(i)])];
    if (ci < 0) continue;
    tree.radius(gs.P.row(i).transpose(), merge_distance, idx, d2, false);
    for (int j : idx) {
      const int cj = comp[static_cast<std::size_t>(gs.face[static_cast<std::size_t>(j)])];
      if (cj >= 0 && cj != ci && uf.unite(static_cast<std::size_t>(ci), static_cast<std::size_t>(cj)) &&
          --t.resolved_components == 1)
        return t;
    }
  }
  return t;
}

EvalResult evaluate(const EvalInputs& in, const EvalParams& params) {
  params.validate();
  if (!in.gt) throw InvalidInputError("evaluate: no GT mesh given");
  if (in.gt->V.rows() == 0) throw InvalidInputError("GT mesh: the mesh has no vertices");
  if (in.gt->F.rows() == 0) throw InvalidInputError("GT mesh: the mesh has no faces");
  in.gt->validate("GT mesh");
  if (in.reconstruction) {
    if (in.reconstruction->V.rows() == 0) throw InvalidInputError("reconstruction: the mesh has no vertices");
    if (in.reconstruction->F.rows() == 0) throw InvalidInputError("reconstruction: the mesh has no faces");
    in.reconstruction->validate("reconstruction");
  }
  if (in.points) {
    if (in.points->rows() == 0) throw InvalidInputError("points: the point set is empty");
    if (!in.points->allFinite()) throw InvalidInputError("points: NaN or Inf in point coordinates");
  }

  EvalResult res;
  res.params = params;
  auto timed = [&res](const char* name, auto&& f) {
    Stopwatch sw;
    f();
    res.timings.emplace_back(name, sw.seconds());
  };
  const Stopwatch total;

  // Normalization fitted to the GT and applied to everything (METRICS.md "Normalization").
  TriangleMesh G = *in.gt;
  gt::SurfaceSamples gs;
  try {
    res.transform = fit_normalization(in.gt->V, params.normalization);
    res.transform.apply(G.V);
    timed("sample_gt", [&] { gs = gt::sample_surface(G, params.n_samples, params.gt_seed()); });
  } catch (const InvalidInputError& e) {
    throw InvalidInputError(std::string("GT mesh: ") + e.what());
  }
  Side g;
  timed("prepare_gt", [&] { g = prepare_side(gs, params); });
  std::unique_ptr<ClosestPointIndex> g_index;
  if (params.mode == DistanceMode::Surface || in.points)
    timed("bvh_gt", [&] { g_index = std::make_unique<ClosestPointIndex>(G, "GT mesh"); });

  if (in.reconstruction) {
    TriangleMesh R = *in.reconstruction;
    res.transform.apply(R.V);
    gt::SurfaceSamples rs;
    timed("sample_reconstruction", [&] {
      try {
        rs = gt::sample_surface(R, params.n_samples, params.reconstruction_seed());
      } catch (const InvalidInputError& e) {
        throw InvalidInputError(std::string("reconstruction: ") + e.what());
      }
    });
    Side r;
    timed("prepare_reconstruction", [&] { r = prepare_side(rs, params); });
    std::unique_ptr<ClosestPointIndex> r_index;
    if (params.mode == DistanceMode::Surface)
      timed("bvh_reconstruction", [&] { r_index = std::make_unique<ClosestPointIndex>(R, "reconstruction"); });
    timed("metrics", [&] { res.reconstruction = compare_sides(g, r, params, g_index.get(), r_index.get()); });
    if (params.health)
      timed("mesh_health", [&] { res.health = mesh_health(*in.reconstruction, params.health_params); });
  }

  if (params.health) timed("gt_topology", [&] { res.gt_topology = gt_topology(G, gs, params.f1_threshold); });

  if (params.ceiling) {
    gt::SurfaceSamples gs2;
    Side g2;
    timed("ceiling", [&] {
      gs2 = gt::sample_surface(G, params.n_samples, params.ceiling_seed());
      g2 = prepare_side(gs2, params);
      res.ceiling = compare_sides(g, g2, params, g_index.get(), g_index.get());
    });
  }

  if (in.points) {
    Points P = *in.points;
    res.transform.apply(P);
    std::optional<FeatureCurves> curves;
    if (in.gt_features) {
      curves = *in.gt_features;
      res.transform.apply(*curves);
    }
    timed("consolidation", [&] {
      res.consolidation = consolidation_metrics(P, *g_index, curves ? &*curves : nullptr, params);
    });
  }
  res.timings.emplace_back("total", total.seconds());
  log_info("evaluation finished in ", total.seconds(), " s");
  return res;
}

}  // namespace rfeps::eval
