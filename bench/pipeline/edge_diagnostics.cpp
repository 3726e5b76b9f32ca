// Diagnostics of the edge-point generation (paper steps 3-5) on built-in shapes: runs the stages
// of consolidate() one by one and explains where the inaccurate edge points and the gaps come from.
//   edge_diagnostics [N] [shapes] [noise levels] [JSON consolidation section] [sampling seed, default 7]
#include "core/allocator.h"
#include "config/consolidation_json.h"
#include "core/normalize.h"
#include "gt/shapes.h"
#include "pipeline/consolidate.h"
#include "pipeline/pca_normals.h"
#include "tests/pipeline/analytic_shapes.h"
#include "tests/pipeline/orientation_checks.h"

#include "bench/pipeline/figures_util.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

namespace {
using namespace rfeps;

using rfeps::figures::quantile;
using rfeps::figures::split;
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / static_cast<double>(v.size());
}

struct Planes {
  std::vector<Eigen::Vector3d> n, c;  // per triangle: unit normal, a vertex
};
Planes planes_of(const TriangleMesh& M) {
  Planes p;
  for (Eigen::Index f = 0; f < M.F.rows(); ++f) {
    const Eigen::Vector3d a = M.V.row(M.F(f, 0)).transpose(), b = M.V.row(M.F(f, 1)).transpose(),
                          c = M.V.row(M.F(f, 2)).transpose();
    p.n.push_back((b - a).cross(c - a).normalized());
    p.c.push_back(a);
  }
  return p;
}

// The GT face "claimed" by (p, n): among the triangles within `reach` of p, the one whose normal
// is closest to n. Returns angle (deg) and signed plane distance of p.
void claimed_face(const test::AnalyticShape& s, const Planes& pl, const Eigen::Vector3d& p, const Eigen::Vector3d& n,
                  double reach, double& angle_deg, double& plane_dist, Eigen::Vector3d* fn = nullptr) {
  double best = -2;
  std::size_t bf = 0;
  for (Eigen::Index f = 0; f < s.mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = s.mesh.V.row(s.mesh.F(f, 0)).transpose(), b = s.mesh.V.row(s.mesh.F(f, 1)).transpose(),
                          c = s.mesh.V.row(s.mesh.F(f, 2)).transpose();
    if ((test::closest_on_triangle(p, a, b, c) - p).norm() > reach) continue;
    const double d = pl.n[static_cast<std::size_t>(f)].dot(n);
    if (d > best) {
      best = d;
      bf = static_cast<std::size_t>(f);
    }
  }
  angle_deg = std::acos(std::clamp(best, -1.0, 1.0)) * 180 / M_PI;
  plane_dist = (p - pl.c[bf]).dot(pl.n[bf]);
  if (fn) *fn = pl.n[bf];
}

// The edge end (corner) nearest p.
Eigen::Vector3d nearest_corner(const test::AnalyticShape& s, const Eigen::Vector3d& p) {
  double best = 1e300;
  Eigen::Vector3d corner = p;
  for (const auto& e : s.edges)
    for (const Eigen::Vector3d& q : {e.a, e.b})
      if ((q - p).norm() < best) {
        best = (q - p).norm();
        corner = q;
      }
  return corner;
}
double distance_to_corners(const test::AnalyticShape& s, const Eigen::Vector3d& p) {
  return (nearest_corner(s, p) - p).norm();
}
// Foot on the nearest edge.
Eigen::Vector3d edge_foot(const test::AnalyticShape& s, const Eigen::Vector3d& p) {
  double best = 1e300;
  Eigen::Vector3d foot = p;
  for (const auto& e : s.edges) {
    const Eigen::Vector3d d = e.b - e.a;
    const double t = std::clamp((p - e.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    const Eigen::Vector3d q = e.a + t * d;
    if ((q - p).norm() < best) {
      best = (q - p).norm();
      foot = q;
    }
  }
  return foot;
}
}  // namespace

int main(int argc, char** argv) {
  rfeps::tune_allocator();
  using namespace rfeps::pipeline;
  const std::size_t N = argc > 1 ? std::stoul(argv[1]) : 50000;
  const auto shapes = split(argc > 2 ? argv[2] : "cube,block");
  const auto levels = split(argc > 3 ? argv[3] : "0");
  ConsolidationParams params;
  if (argc > 4) params = config::consolidation_from_json(nlohmann::json::parse(argv[4]));
  const std::uint64_t seed = argc > 5 ? std::stoull(argv[5]) : 7;  // sampling seed
  for (const auto& name : shapes)
    for (const auto& lv : levels) {
      const double level = std::stod(lv);
      const test::SampledShape ss = test::sample(test::builtin_shape(name), N, level, seed);
      const test::AnalyticShape& S = ss.shape;
      const Planes pl = planes_of(S.mesh);
      // Steps as in consolidate() (the shapes are already in [-0.5,0.5]^3 up to the similarity).
      const Similarity sim = fit_normalization(ss.cloud.P, Normalization::UnitCube);
      Points P = ss.cloud.P;
      sim.apply(P);
      const NeighbourhoodResult nbr = build_neighbourhoods(P, params.neighbourhood);
      const auto& nb = nbr.nb;
      const DenoiseResult d = denoise(P, nbr, params.denoise);
      const EdgeZoneResult ez = edge_zone(d.P, d.N, nb, params.edge_zone);
      NormalRegularizationResult nr = regularize_normals(d.P, d.N, nb, ez.in_zone, params.normal_regularization, nbr.r);
      const RefinePointsResult rp = refine_points(d.P, nr.N, nb, nbr.delta, ez.in_zone, params.refine_points);
      Points N5 = rp.N;
      if (params.renormalize_after_refinement)
        renormalize_off_zone(rp.P, nb, ez.in_zone, params.denoise.sharp_curvature_f, N5);
      EdgePointsResult ep = edge_points_step(rp.P, N5, nb, ez.in_zone, nbr.delta, nbr.r, params.edge_points);
      // Back to the GT frame.
      auto back = [&](Points X) {
        sim.invert(X);
        return X;
      };
      const Points P1 = back(d.P), P4 = back(rp.P), E = back(ep.P);
      const double delta = nbr.delta * sim.scale, r = nbr.r * sim.scale;
      const Eigen::Index n = P.rows();
      std::printf("=== %s noise %.4f: n %ld delta %.5f zone %zu edge %ld dropped %zu refine-it %d\n", name.c_str(),
                  level, static_cast<long>(n), delta, ez.count, static_cast<long>(E.rows()), ep.dropped, rp.iterations);

      // Per-point: GT distance to an edge (input), claimed-face angle and plane distance after
      // step 1 normals / step 3 / final (step 5 input).
      std::vector<double> tdist(n);
      for (Eigen::Index i = 0; i < n; ++i) tdist[i] = test::distance_to_edges(S, ss.cloud.P.row(i).transpose());
      // A. Normals and positions of points within r of an edge, by category.
      {
        std::vector<double> ang1[2], ang5[2], pd1[2], pd4[2];
        for (Eigen::Index i = 0; i < n; ++i) {
          if (tdist[i] > r) continue;
          const int z = ez.in_zone[i] ? 1 : 0;
          double a, pd;
          claimed_face(S, pl, P1.row(i).transpose(), d.N.row(i).transpose(), r, a, pd);
          ang1[z].push_back(a);
          pd1[z].push_back(std::abs(pd) / delta);
          claimed_face(S, pl, P4.row(i).transpose(), N5.row(i).transpose(), r, a, pd);
          ang5[z].push_back(a);
          pd4[z].push_back(std::abs(pd) / delta);
        }
        for (int z = 0; z < 2; ++z)
          std::printf("  within r, %s (%zu): normal err deg step1 mean %.3f p95 %.3f | step5-in mean %.3f p95 %.3f "
                      "max %.2f | |plane dist|/d step1 mean %.4f p95 %.4f, step4 mean %.4f p95 %.4f\n",
                      z ? "zone    " : "non-zone", ang1[z].size(), mean(ang1[z]), quantile(ang1[z], 0.95), mean(ang5[z]),
                      quantile(ang5[z], 0.95), quantile(ang5[z], 1.0), mean(pd1[z]), quantile(pd1[z], 0.95),
                      mean(pd4[z]), quantile(pd4[z], 0.95));
        // Far from edges.
        std::vector<double> far1, far4;
        for (Eigen::Index i = 0; i < n; ++i) {
          if (tdist[i] <= 2 * r) continue;
          double a, pd;
          claimed_face(S, pl, P1.row(i).transpose(), d.N.row(i).transpose(), r, a, pd);
          far1.push_back(std::abs(pd) / delta);
          claimed_face(S, pl, P4.row(i).transpose(), N5.row(i).transpose(), r, a, pd);
          far4.push_back(std::abs(pd) / delta);
        }
        std::printf("  farther than 2r: |plane dist|/d step1 mean %.4f, step4 mean %.4f\n", mean(far1), mean(far4));
      }
      // A2. Displacement off the point's own GT face plane vs distance to the edge (step 1, step 4).
      {
        const double bins[] = {0, 0.5, 1, 2, 3, 4, 6, 1e9};
        std::vector<double> b1[7], b4[7], nerr[7];
        for (Eigen::Index i = 0; i < n; ++i) {
          Eigen::Vector3d fn = Eigen::Vector3d::UnitZ();
          const Eigen::Vector3d p0 = ss.cloud.P.row(i).transpose();
          test::distance_to_mesh(S, p0, &fn);
          const double t = tdist[i] / delta;
          int b = 0;
          while (t >= bins[b + 1]) ++b;
          b1[b].push_back(std::abs((P1.row(i).transpose() - p0).dot(fn)) / delta);
          b4[b].push_back(std::abs((P4.row(i).transpose() - p0).dot(fn)) / delta);
          nerr[b].push_back(std::acos(std::clamp(std::abs(N5.row(i).dot(fn.transpose())), 0.0, 1.0)) * 180 / M_PI);
        }
        for (int b = 0; b < 7; ++b)
          std::printf("  edge dist [%g,%g) d (%zu): |own-plane disp|/d step1 mean %.4f p95 %.4f, step4 mean %.4f p95 %.4f;"
                      " step5 normal vs own face deg mean %.3f median %.3f\n",
                      bins[b], bins[b + 1], b1[b].size(), mean(b1[b]), quantile(b1[b], 0.95), mean(b4[b]),
                      quantile(b4[b], 0.95), mean(nerr[b]), quantile(nerr[b], 0.5));
      }
      // B. Edge points by source: distance to corner, distance to edge.
      {
        const double cb[] = {0, 2, 4, 8, 1e9};
        for (int b = 0; b < 4; ++b) {
          std::size_t cnt = 0, good = 0;
          std::vector<double> dd;
          for (Eigen::Index t = 0; t < E.rows(); ++t) {
            const Eigen::Vector3d src = ss.cloud.P.row(ep.source[t]).transpose();
            const double c = distance_to_corners(S, src) / delta;
            if (c < cb[b] || c >= cb[b + 1]) continue;
            const double de = test::distance_to_edges(S, E.row(t).transpose()) / delta;
            ++cnt;
            good += de <= 0.1;
            dd.push_back(de);
          }
          std::printf("  corner dist [%g,%g) d: %zu edge pts, in.1d %.3f, median %.3f, p95 %.3f\n", cb[b], cb[b + 1], cnt,
                      cnt ? double(good) / cnt : 0.0, quantile(dd, 0.5), quantile(dd, 0.95));
        }
        {  // the points inserted by fill_edge_gaps (the last ep.filled rows)
          std::size_t good = 0;
          std::vector<double> dd;
          for (Eigen::Index t = E.rows() - static_cast<Eigen::Index>(ep.filled); t < E.rows(); ++t) {
            const double de = test::distance_to_edges(S, E.row(t).transpose()) / delta;
            good += de <= 0.1;
            dd.push_back(de);
          }
          std::printf("  filled: %zu edge pts, in.1d %.3f, median %.3f, p95 %.3f\n", ep.filled,
                      ep.filled ? double(good) / static_cast<double>(ep.filled) : 0.0, quantile(dd, 0.5),
                      quantile(dd, 0.95));
        }
        const double tb[] = {0, 0.5, 1, 1.5, 2, 1e9};
        for (int b = 0; b < 5; ++b) {
          std::size_t cnt = 0, good = 0;
          std::vector<double> dd;
          for (Eigen::Index t = 0; t < E.rows(); ++t) {
            const double ts = tdist[ep.source[t]] / delta;
            if (ts < tb[b] || ts >= tb[b + 1]) continue;
            const double de = test::distance_to_edges(S, E.row(t).transpose()) / delta;
            ++cnt;
            good += de <= 0.1;
            dd.push_back(de);
          }
          std::printf("  source edge dist [%g,%g) d: %zu edge pts, in.1d %.3f, median %.3f, p95 %.3f\n", tb[b], tb[b + 1],
                      cnt, cnt ? double(good) / cnt : 0.0, quantile(dd, 0.5), quantile(dd, 0.95));
        }
      }
      // F. Edge points by the kind of GT curve nearest to them: a segment is "curved" when a
      // segment continuing it turns by 0.5-30 degrees (a tessellated circle); a true corner is a
      // segment end where no segment continues within 30 degrees, or where three or more meet.
      {
        const std::size_t ns = S.edges.size();
        std::vector<int> curved(ns, 0);
        std::vector<Eigen::Vector3d> corners;
        auto same = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).norm() < 1e-9; };
        for (std::size_t s = 0; s < ns; ++s) {
          for (int end = 0; end < 2; ++end) {
            const Eigen::Vector3d q = end ? S.edges[s].b : S.edges[s].a;
            const Eigen::Vector3d ds = (end ? S.edges[s].b - S.edges[s].a : S.edges[s].a - S.edges[s].b).normalized();
            int meet = 1;
            double best_turn = 180;
            for (std::size_t u = 0; u < ns; ++u) {
              if (u == s) continue;
              Eigen::Vector3d du;
              if (same(S.edges[u].a, q)) du = (S.edges[u].b - S.edges[u].a).normalized();
              else if (same(S.edges[u].b, q)) du = (S.edges[u].a - S.edges[u].b).normalized();
              else continue;
              ++meet;
              best_turn = std::min(best_turn, std::acos(std::clamp(ds.dot(du), -1.0, 1.0)) * 180 / M_PI);
            }
            if (best_turn > 0.5 && best_turn < 30) curved[s] = 1;
            if ((best_turn >= 30 || meet >= 3) && s < ns) corners.push_back(q);
          }
        }
        auto nearest_seg = [&](const Eigen::Vector3d& p) {
          std::size_t bs = 0;
          double bd = 1e300;
          for (std::size_t s = 0; s < ns; ++s) {
            const double d = test::point_segment_distance(p, S.edges[s]);
            if (d < bd) { bd = d; bs = s; }
          }
          return bs;
        };
        const double cb[] = {0, 1, 2, 3, 4, 8, 1e9};
        {  // the misses among the points inserted by fill_edge_gaps, by curve kind and corner distance
          std::size_t miss[2][6] = {}, all[2][6] = {};
          for (Eigen::Index t = E.rows() - static_cast<Eigen::Index>(ep.filled); t < E.rows(); ++t) {
            const Eigen::Vector3d z = E.row(t).transpose();
            const std::size_t s = nearest_seg(z);
            double dc = 1e300;
            for (const auto& q : corners) dc = std::min(dc, (q - z).norm());
            dc /= delta;
            int b = 0;
            while (b < 5 && dc >= cb[b + 1]) ++b;
            ++all[curved[s]][b];
            miss[curved[s]][b] += test::distance_to_edges(S, z) / delta > 0.1;
          }
          for (int k = 0; k < 2; ++k)
            for (int b = 0; b < 6; ++b)
              if (all[k][b])
                std::printf("  filled, %s curve, true-corner dist [%g,%g) d: %zu pts, misses %zu\n", k ? "curved  " : "straight",
                            cb[b], cb[b + 1], all[k][b], miss[k][b]);
        }
        std::size_t cnt[2][6] = {}, good[2][6] = {};
        std::vector<double> cerr[6];
        for (Eigen::Index t = 0; t < E.rows(); ++t) {
          const Eigen::Vector3d z = E.row(t).transpose();
          const Eigen::Vector3d src = ss.cloud.P.row(ep.source[t]).transpose();
          const std::size_t s = nearest_seg(src);
          double dc = 1e300;
          for (const auto& q : corners) dc = std::min(dc, (q - src).norm());
          dc /= delta;
          int b = 0;
          while (b < 5 && dc >= cb[b + 1]) ++b;
          const double de = test::distance_to_edges(S, z) / delta;
          ++cnt[curved[s]][b];
          good[curved[s]][b] += de <= 0.1;
          if (!curved[s]) continue;
          // Which inputs put z off the curve: equa:6 on (GT positions | step-4 positions) x
          // (GT face normals | step-5 normals).
          const std::size_t i = static_cast<std::size_t>(ep.source[t]);
          std::vector<Eigen::Vector3d> pg, p4, ng, n5, nz, no;
          for (const int* j = nb.begin(i); j != nb.end(i); ++j) {
            nz.push_back(ez.in_zone[*j] ? Eigen::Vector3d(N5.row(*j).transpose()) : Eigen::Vector3d(ss.cloud.N.row(*j).transpose()));
            no.push_back(!ez.in_zone[*j] ? Eigen::Vector3d(N5.row(*j).transpose()) : Eigen::Vector3d(ss.cloud.N.row(*j).transpose()));
            pg.push_back(ss.cloud.P.row(*j).transpose());
            p4.push_back(P4.row(*j).transpose());
            ng.push_back(ss.cloud.N.row(*j).transpose());
            n5.push_back(N5.row(*j).transpose());
          }
          const double mu = params.edge_points.mu;
          const Eigen::Vector3d pgi = ss.cloud.P.row(static_cast<Eigen::Index>(i)).transpose(),
                                p4i = P4.row(static_cast<Eigen::Index>(i)).transpose();
          cerr[0].push_back(test::distance_to_edges(S, solve_edge_point(pgi, pg, ng, mu)) / delta);
          cerr[1].push_back(test::distance_to_edges(S, solve_edge_point(pgi, pg, n5, mu)) / delta);
          cerr[2].push_back(test::distance_to_edges(S, solve_edge_point(p4i, p4, ng, mu)) / delta);
          cerr[3].push_back(de);
          cerr[4].push_back(test::distance_to_edges(S, solve_edge_point(pgi, pg, nz, mu)) / delta);
          cerr[5].push_back(test::distance_to_edges(S, solve_edge_point(pgi, pg, no, mu)) / delta);
        }
        {  // normal errors of the zone points nearest a curved segment: wall (GT |n_z| < 0.5) / cap
          std::vector<double> ang[2];
          std::size_t wrong_face[2] = {0, 0};
          for (Eigen::Index i = 0; i < n; ++i) {
            if (!ez.in_zone[static_cast<std::size_t>(i)]) continue;
            const Eigen::Vector3d pi = ss.cloud.P.row(i).transpose();
            if (!curved[nearest_seg(pi)]) continue;
            const Eigen::Vector3d g = ss.cloud.N.row(i).transpose();
            const int k = std::abs(g.z()) < 0.5 ? 0 : 1;
            const double a = std::acos(std::clamp(std::abs(g.dot(N5.row(i).transpose())), 0.0, 1.0)) * 180 / M_PI;
            if (a > 30) ++wrong_face[k];
            else ang[k].push_back(a);
          }
          {  // off-zone wall points near curved rims: step-1 and own-ball PCA normal errors by rim distance
            const Points Npca = pca_normals(d.P, nb);
            const double bins[] = {0, 1, 2, 3, 4, 6};
            std::vector<double> e1[5], ep[5];
            for (Eigen::Index i = 0; i < n; ++i) {
              if (ez.in_zone[static_cast<std::size_t>(i)]) continue;
              const Eigen::Vector3d pi = ss.cloud.P.row(i).transpose();
              const Eigen::Vector3d g = ss.cloud.N.row(i).transpose();
              if (std::abs(g.z()) >= 0.5 || !curved[nearest_seg(pi)]) continue;
              const double t = tdist[i] / delta;
              int b = 0;
              while (b < 5 && t >= bins[b + 1]) ++b;
              if (b >= 5) continue;
              e1[b].push_back(std::acos(std::clamp(std::abs(g.dot(d.N.row(i).transpose())), 0.0, 1.0)) * 180 / M_PI);
              ep[b].push_back(std::acos(std::clamp(std::abs(g.dot(Npca.row(i).transpose())), 0.0, 1.0)) * 180 / M_PI);
            }
            for (int b = 0; b < 5; ++b)
              std::printf("  off-zone wall pts, rim dist [%g,%g) d: %zu, step-1 normal err median %.2f p95 %.2f | own-ball PCA median %.2f p95 %.2f\n",
                          bins[b], bins[b + 1], e1[b].size(), quantile(e1[b], 0.5), quantile(e1[b], 0.95), quantile(ep[b], 0.5),
                          quantile(ep[b], 0.95));
          }
          for (int k = 0; k < 2; ++k)
            std::printf("  curved-rim zone pts on the %s: %zu, other face's normal %zu, else error deg mean %.2f median %.2f p95 %.2f\n",
                        k ? "cap " : "wall", ang[k].size() + wrong_face[k], wrong_face[k], mean(ang[k]), quantile(ang[k], 0.5),
                        quantile(ang[k], 0.95));
        }
        const char* what[] = {"GT pos, GT normals", "GT pos, step-5 normals", "step-4 pos, GT normals", "actual",
                              "GT pos, step-5 zone normals", "GT pos, step-5 off-zone normals"};
        for (int k = 0; k < 6; ++k) {
          std::size_t g = 0;
          for (double x : cerr[k]) g += x <= 0.1;
          std::printf("  curved, equa:6 with %-24s in.1d %.3f median %.3f p95 %.3f\n", what[k],
                      cerr[k].empty() ? 0.0 : double(g) / double(cerr[k].size()), quantile(cerr[k], 0.5),
                      quantile(cerr[k], 0.95));
        }
        for (int k = 0; k < 2; ++k)
          for (int b = 0; b < 6; ++b)
            if (cnt[k][b])
              std::printf("  %s curve, true-corner dist [%g,%g) d: %zu edge pts, in.1d %.3f, misses %zu\n",
                          k ? "curved  " : "straight", cb[b], cb[b + 1], cnt[k][b], double(good[k][b]) / double(cnt[k][b]),
                          cnt[k][b] - good[k][b]);
      }
      // E. Inaccurate edge points whose source is within 2 delta of a corner (the first 8):
      // how many of their neighbours carry a normal of no face they lie on (> 10 degrees off),
      // and the plane residuals of the neighbours at the corner.
      {
        int shown = 0;
        for (Eigen::Index t = 0; t < E.rows() && shown < 8; ++t) {
          const int i = ep.source[t];
          const Eigen::Vector3d src = ss.cloud.P.row(i).transpose(), z = E.row(t).transpose();
          const Eigen::Vector3d corner = nearest_corner(S, src);
          const double bc = (corner - src).norm();
          if (bc >= 2 * delta) continue;
          const double de = test::distance_to_edges(S, z) / delta;
          if (de <= 0.1) continue;
          ++shown;
          int wrong = 0, wrong_zone = 0, zone_n = 0;
          double max_res = 0, max_res_ok = 0;
          for (const int* j = nb.begin(i); j != nb.end(i); ++j) {
            const Eigen::Vector3d pj = P4.row(*j).transpose(), nj = N5.row(*j).transpose();
            double a, pd;
            claimed_face(S, pl, ss.cloud.P.row(*j).transpose(), nj, 0.05 * delta, a, pd);
            const double rc = std::abs((corner - pj).dot(nj)) / delta;
            zone_n += ez.in_zone[*j];
            if (a > 10) {
              ++wrong;
              wrong_zone += ez.in_zone[*j];
              max_res = std::max(max_res, rc);
            } else {
              max_res_ok = std::max(max_res_ok, rc);
            }
          }
          std::printf("  bad corner pt: src %.2f d from corner, z %.2f d from corner, %.3f d from edges; ball %zu (%d zone), "
                      "%d wrong normals (%d zone), residual at corner: wrong max %.2f d, right max %.3f d\n",
                      bc / delta, (z - corner).norm() / delta, de, nb.count(static_cast<std::size_t>(i)), zone_n, wrong,
                      wrong_zone, max_res, max_res_ok);
        }
      }
      // C. For edge points away from corners (> 4 delta): the plane residuals of their neighbours
      // at the GT foot point, split into zone / non-zone neighbours; and for good vs bad points.
      {
        std::vector<double> res[2][2], ang[2][2];  // [bad][zone]
        std::size_t count[2] = {0, 0};
        std::vector<double> predicted_err;  // |A^{-1} sum n n^T (foot - p_j)| approx
        for (Eigen::Index t = 0; t < E.rows(); ++t) {
          const int i = ep.source[t];
          const Eigen::Vector3d src = ss.cloud.P.row(i).transpose();
          if (distance_to_corners(S, src) < 4 * delta) continue;
          const Eigen::Vector3d z = E.row(t).transpose();
          const int bad = test::distance_to_edges(S, z) > 0.1 * delta;
          ++count[bad];
          const Eigen::Vector3d foot = edge_foot(S, z);
          for (const int* j = nb.begin(i); j != nb.end(i); ++j) {
            const Eigen::Vector3d pj = P4.row(*j).transpose(), nj = N5.row(*j).transpose();
            const int zj = ez.in_zone[*j] ? 1 : 0;
            res[bad][zj].push_back(std::abs((foot - pj).dot(nj)) / delta);
            double a, pd;
            claimed_face(S, pl, pj, nj, r, a, pd);
            ang[bad][zj].push_back(a);
          }
        }
        for (int b = 0; b < 2; ++b)
          for (int zj = 0; zj < 2; ++zj)
            std::printf("  %s edge pts (%zu), %s nbrs: |(foot-p_j).n_j|/d mean %.4f p95 %.4f; n_j err deg mean %.3f "
                        "p95 %.3f\n",
                        b ? "bad " : "good", count[b], zj ? "zone" : "off ", mean(res[b][zj]),
                        quantile(res[b][zj], 0.95), mean(ang[b][zj]), quantile(ang[b][zj], 0.95));
      }
      // C2. Slide of the generated points along the edge (equa:6 fixes that coordinate only by mu).
      {
        std::vector<double> slide;
        for (Eigen::Index t = 0; t < E.rows(); ++t) {
          const Eigen::Vector3d z = E.row(t).transpose(), p4 = P4.row(ep.source[t]).transpose();
          double best = 1e300;
          Eigen::Vector3d dir = Eigen::Vector3d::UnitX();
          for (const auto& e : S.edges) {
            const double dd = test::point_segment_distance(z, e);
            if (dd < best) {
              best = dd;
              dir = (e.b - e.a).normalized();
            }
          }
          slide.push_back(std::abs((z - p4).dot(dir)) / delta);
        }
        std::size_t big = 0;
        for (double v : slide) big += v > 1.0;
        std::printf("  slide along the edge /d: median %.3f p95 %.3f max %.2f, > 1 d: %zu\n", quantile(slide, 0.5),
                    quantile(slide, 0.95), quantile(slide, 1.0), big);
        std::printf("  refine: %zu variables, %d iterations, objective %.4e -> %.4e\n", rp.variables,
                    rp.iterations, rp.objective_initial, rp.objective_final);
      }
      // D. Gaps > 3 delta: where along the edge, and why.
      {
        const double tube = 0.5 * delta;
        int gaps = 0;
        for (const auto& e : S.edges) {
          const Eigen::Vector3d dv = e.b - e.a;
          const double len = dv.norm();
          const std::vector<double> tt = test::edge_parameters(e, E, tube);
          for (std::size_t k = 1; k < tt.size(); ++k) {
            const double g = tt[k] - tt[k - 1];
            if (g <= 3 * delta) continue;
            ++gaps;
            if (gaps > 6) continue;
            // Points of the input within r of this gap's interior part of the edge.
            std::size_t near = 0, zone = 0, gen = 0, gen_off = 0;
            for (Eigen::Index i = 0; i < n; ++i) {
              const Eigen::Vector3d p = ss.cloud.P.row(i).transpose();
              const double u = (p - e.a).dot(dv) / len;
              if (u < tt[k - 1] || u > tt[k]) continue;
              if (test::point_segment_distance(p, e) > 0.5 * r) continue;
              ++near;
              zone += ez.in_zone[i];
            }
            for (Eigen::Index t = 0; t < E.rows(); ++t) {
              const Eigen::Vector3d p = ss.cloud.P.row(ep.source[t]).transpose();
              const double u = (p - e.a).dot(dv) / len;
              if (u < tt[k - 1] || u > tt[k] || test::point_segment_distance(p, e) > 0.5 * r) continue;
              ++gen;
              gen_off += test::point_segment_distance(E.row(t).transpose(), e) > tube;
            }
            if (gaps <= 2) {
              // Per point of the gap: distance to the edge, ball size, the step-1 normal's angle to
              // its own GT face, and step 2's Angle(n1,n2) and Cost.
              for (Eigen::Index i = 0; i < n; ++i) {
                const Eigen::Vector3d p = ss.cloud.P.row(i).transpose();
                const double u = (p - e.a).dot(dv) / len;
                if (u < tt[k - 1] - r || u > tt[k] + r) continue;
                const double de = test::point_segment_distance(p, e);
                if (de > r) continue;
                double a1 = 0, pd = 0;
                claimed_face(S, pl, p, d.N.row(i).transpose(), 0.05 * delta, a1, pd);
                int other = 0;  // ball members whose step-1 normal is > 30 degrees from p_i's
                for (const int* j = nb.begin(static_cast<std::size_t>(i)); j != nb.end(static_cast<std::size_t>(i)); ++j)
                  other += d.N.row(*j).dot(d.N.row(i)) < std::cos(M_PI / 6);
                std::printf("    pt at u %.2f d, edge dist %.2f d: ball %zu (%d other-face normals), step1 normal vs own "
                            "face %.1f deg, zone %d angle %.1f cost %.3f\n",
                            (u - tt[k - 1]) / delta, de / delta, nb.count(static_cast<std::size_t>(i)), other, a1,
                            static_cast<int>(ez.in_zone[static_cast<std::size_t>(i)]),
                            ez.angle_deg[static_cast<std::size_t>(i)], ez.cost[static_cast<std::size_t>(i)]);
              }
            }
            if (gaps <= 2) {
              // The edge points around the gap (within 3 delta of the edge, 4 delta beyond its ends).
              for (Eigen::Index t = 0; t < E.rows(); ++t) {
                const Eigen::Vector3d z = E.row(t).transpose();
                const double u = (z - e.a).dot(dv) / len;
                if (u < tt[k - 1] - 4 * delta || u > tt[k] + 4 * delta) continue;
                const double de = test::point_segment_distance(z, e);
                if (de > 3 * delta) continue;
                std::printf("    edge pt %ld at u %.2f d, %.2f d from the edge, %.2f d from any edge%s\n", static_cast<long>(t),
                            (u - tt[k - 1]) / delta, de / delta, test::distance_to_edges(S, z) / delta,
                            t >= E.rows() - static_cast<Eigen::Index>(ep.filled) ? " (filled)" : "");
              }
            }
            const long dropped_src = static_cast<long>(zone) - static_cast<long>(gen);
            std::printf("  gap %.2f d on edge len %.2f d at [%.2f, %.2f] d from its end: %zu pts within r/2, %zu zone, %zu "
                        "generated (%zu off the tube), %ld dropped\n",
                        g / delta, len / delta, tt[k - 1] / delta, (len - tt[k]) / delta, near, zone, gen, gen_off,
                        dropped_src);
          }
        }
        std::printf("  %d gaps > 3 delta\n", gaps);
      }
    }
  return 0;
}
