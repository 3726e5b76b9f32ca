#include "gt/shapes.h"

#include "core/errors.h"
#include "gt/extrusion.h"
#include "gt/features.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>

namespace rfeps::gt {

namespace {

constexpr double kPi = 3.14159265358979323846;
using Vec2 = Eigen::Vector2d;

ProfileLoop rect_loop(double x0, double y0, double x1, double y1) {
  return polygon_loop({Vec2(x0, y0), Vec2(x1, y0), Vec2(x1, y1), Vec2(x0, y1)});
}

// Block: 1 x 0.6 x 0.5. Bottom plate (z -0.25..-0.05) over the whole footprint with a U-slot
// (rounded end) cut in from +x; a first step (z -0.05..0.1) over x <= 0.15; a second step
// (z 0.1..0.25) split by a groove x in [-0.32, -0.2], with a blind round pocket in its -x part.
// A round hole (r 0.1) goes through all three layers (genus 1).
ShapeModel make_block(double tol) {
  const Vec2 hole_c(-0.02, 0.0);
  const double hole_r = 0.1;
  const ProfileLoop hole = circle_loop(hole_c, hole_r, circle_segments(hole_r, tol));

  // Bottom plate outline with the U-slot: straight sides y = +-w from x = 0.5 to x = xs, then a
  // half circle of radius w around (xs, 0); its end points are tangent (no corner).
  const double w = 0.07, xs = 0.33;
  ProfileLoop plate;
  auto add = [&](double x, double y, bool corner) {
    plate.points.emplace_back(x, y);
    plate.corner.push_back(corner);
  };
  add(-0.5, -0.3, true);
  add(0.5, -0.3, true);
  add(0.5, -w, true);
  add(xs, -w, false);
  const int half = circle_segments(w, tol) / 2;
  for (int k = 1; k < half; ++k) {
    const double t = 1.5 * kPi - kPi * k / half;  // from 270 down to 90 degrees, through 180
    add(xs + w * std::cos(t), w * std::sin(t), false);
  }
  add(xs, w, false);
  add(0.5, w, true);
  add(0.5, 0.3, true);
  add(-0.5, 0.3, true);

  const double pocket_r = 0.05;
  const ProfileLoop pocket = circle_loop(Vec2(-0.41, 0.12), pocket_r, circle_segments(pocket_r, tol));

  std::vector<ExtrusionLayer> layers(3);
  layers[0] = {-0.25, -0.05, {plate, hole}};
  layers[1] = {-0.05, 0.1, {rect_loop(-0.5, -0.3, 0.15, 0.3), hole}};
  layers[2] = {0.1, 0.25, {rect_loop(-0.5, -0.3, -0.32, 0.3), pocket, rect_loop(-0.2, -0.3, 0.15, 0.3), hole}};
  return extrude_layers("block", std::move(layers), 1);
}

// L-bracket: base flange 1 x 0.6 x 0.15 with two round mounting holes (genus 2), and a vertical
// flange 0.15 thick at x = -0.5 rising to z = 0.5.
ShapeModel make_lbracket(double tol) {
  const double r = 0.07;
  const int n = circle_segments(r, tol);
  std::vector<ExtrusionLayer> layers(2);
  layers[0] = {-0.5, -0.35,
               {rect_loop(-0.5, -0.3, 0.5, 0.3), circle_loop(Vec2(0.2, -0.13), r, n),
                circle_loop(Vec2(0.2, 0.13), r, n)}};
  layers[1] = {-0.35, 0.5, {rect_loop(-0.5, -0.3, -0.35, 0.3)}};
  return extrude_layers("lbracket", std::move(layers), 2);
}

ShapeModel make_cylinder(double tol) {
  std::vector<ExtrusionLayer> layers(1);
  layers[0] = {-0.5, 0.5, {circle_loop(Vec2(0, 0), 0.5, circle_segments(0.5, tol))}};
  return extrude_layers("cylinder", std::move(layers), 0);
}

std::string format_angle(double d) {
  std::ostringstream s;
  s << d;
  return s.str();
}

}  // namespace

void ShapeParams::validate() const {
  if (!(chord_tolerance > 0 && chord_tolerance <= 0.01))
    throw InvalidInputError("shapes: chord_tolerance must be in (0, 0.01], got " +
                            std::to_string(chord_tolerance));
}

int circle_segments(double radius, double chord_tolerance) {
  if (!(radius > 0) || !(chord_tolerance > 0))
    throw InvalidInputError("circle_segments: radius and chord_tolerance must be > 0");
  if (chord_tolerance >= radius) return 8;
  // Chord error of an n-gon: r (1 - cos(pi / n)).
  const double n = kPi / std::acos(1.0 - chord_tolerance / radius);
  return std::max(8, 4 * static_cast<int>(std::ceil(n / 4.0 - 1e-12)));
}

std::vector<std::string> shape_names() {
  return {"cube", "block", "lbracket", "cylinder", "sphere",
          "wedge30", "wedge60", "wedge90", "wedge120", "wedge150"};
}

ShapeModel make_shape(const std::string& name, const ShapeParams& params) {
  params.validate();
  const double tol = params.chord_tolerance;
  if (name == "cube") {
    ShapeModel m = make_box(Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5), 1);
    m.name = "cube";
    return m;
  }
  if (name == "block") return make_block(tol);
  if (name == "lbracket") return make_lbracket(tol);
  if (name == "cylinder") return make_cylinder(tol);
  if (name == "sphere") {
    ShapeModel m = make_sphere(0.5, tol);
    m.name = "sphere";
    return m;
  }
  if (name.rfind("wedge", 0) == 0 && name.size() > 5) {
    const std::string num = name.substr(5);
    std::size_t used = 0;
    double d = 0;
    try {
      d = std::stod(num, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == num.size() && std::isfinite(d)) {
      ShapeModel m = make_wedge(d);
      m.name = name;
      return m;
    }
  }
  std::string list;
  for (const auto& n : shape_names()) list += (list.empty() ? "" : ", ") + n;
  throw InvalidInputError("unknown shape '" + name + "' (known: " + list +
                          "; any wedgeD with D in [30, 150])");
}

ShapeModel make_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int segments) {
  if (!lo.allFinite() || !hi.allFinite() || !(lo.array() < hi.array()).all())
    throw InvalidInputError("make_box: lo must be < hi in every coordinate");
  if (segments < 1) throw InvalidInputError("make_box: segments must be >= 1");
  const int s = segments;
  std::map<std::array<int, 3>, int> vid_of;
  std::vector<Eigen::Vector3d> V;
  auto vid = [&](std::array<int, 3> g) {
    auto [it, inserted] = vid_of.emplace(g, static_cast<int>(V.size()));
    if (inserted) {
      Eigen::Vector3d p;
      for (int c = 0; c < 3; ++c)
        p[c] = g[static_cast<std::size_t>(c)] == s ? hi[c] : lo[c] + (hi[c] - lo[c]) * g[static_cast<std::size_t>(c)] / s;
      V.push_back(p);
    }
    return it->second;
  };
  std::vector<std::array<int, 3>> F;
  for (int a = 0; a < 3; ++a) {
    // (u, v, a) is a cyclic permutation, so e_u x e_v = e_a.
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    for (int side = 0; side <= 1; ++side)
      for (int i = 0; i < s; ++i)
        for (int j = 0; j < s; ++j) {
          auto g = [&](int di, int dj) {
            std::array<int, 3> q{};
            q[static_cast<std::size_t>(a)] = side * s;
            q[static_cast<std::size_t>(u)] = i + di;
            q[static_cast<std::size_t>(v)] = j + dj;
            return vid(q);
          };
          const int q00 = g(0, 0), q10 = g(1, 0), q11 = g(1, 1), q01 = g(0, 1);
          if (side == 1) {  // outward normal +e_a: counter-clockwise in (u, v)
            F.push_back({q00, q10, q11});
            F.push_back({q00, q11, q01});
          } else {
            F.push_back({q00, q11, q10});
            F.push_back({q00, q01, q11});
          }
        }
  }
  // The 12 edges: lines along axis a with the two other grid coordinates in {0, s}.
  std::vector<std::array<int, 2>> fe;
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    for (int cu = 0; cu <= s; cu += s)
      for (int cv = 0; cv <= s; cv += s)
        for (int i = 0; i < s; ++i) {
          std::array<int, 3> p{}, q{};
          p[static_cast<std::size_t>(u)] = q[static_cast<std::size_t>(u)] = cu;
          p[static_cast<std::size_t>(v)] = q[static_cast<std::size_t>(v)] = cv;
          p[static_cast<std::size_t>(a)] = i;
          q[static_cast<std::size_t>(a)] = i + 1;
          fe.push_back({vid(p), vid(q)});
        }
  }
  ShapeModel m;
  m.name = "box";
  m.mesh.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) m.mesh.V.row(static_cast<Eigen::Index>(i)) = V[i].transpose();
  m.mesh.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i)
    for (int c = 0; c < 3; ++c) m.mesh.F(static_cast<Eigen::Index>(i), c) = F[i][static_cast<std::size_t>(c)];
  m.features = chain_edges(m.mesh.V, fe);
  return m;
}

ShapeModel make_wedge(double dihedral_deg) {
  if (!(dihedral_deg >= 30 && dihedral_deg <= 150))
    throw InvalidInputError("make_wedge: the dihedral angle must be in [30, 150] degrees, got " +
                            format_angle(dihedral_deg));
  // Isosceles cross-section: apex (0, h/2), base y = -h/2 of width w, tan(D/2) = (w/2) / h,
  // scaled so that max(w, h) = 1.
  const double t = std::tan(dihedral_deg * kPi / 360.0);
  double w = 1, h = 0.5 / t;
  if (h > 1) {
    h = 1;
    w = 2 * t;
  }
  std::vector<ExtrusionLayer> layers(1);
  layers[0] = {-0.5, 0.5, {polygon_loop({Vec2(-w / 2, -h / 2), Vec2(w / 2, -h / 2), Vec2(0, h / 2)})}};
  return extrude_layers("wedge" + format_angle(dihedral_deg), std::move(layers), 0);
}

ShapeModel make_sphere(double radius, double chord_tolerance) {
  if (!(radius > 0) || !(chord_tolerance > 0))
    throw InvalidInputError("make_sphere: radius and chord_tolerance must be > 0");
  // 8 subdivisions (1.3M faces) reach a deviation of about 3.1e-6 radius; finer is refused.
  if (chord_tolerance < 4e-6 * radius)
    throw InvalidInputError("make_sphere: chord_tolerance below 4e-6 x radius needs more than "
                            "1.3M faces");
  const double g = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> V = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                                    {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                                    {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  for (auto& v : V) v = v.normalized() * radius;
  std::vector<std::array<int, 3>> F = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  auto deviation = [&]() {
    double dev = 0;
    for (const auto& f : F) {
      const Eigen::Vector3d n = (V[f[1]] - V[f[0]]).cross(V[f[2]] - V[f[0]]).normalized();
      dev = std::max(dev, radius - std::abs(n.dot(V[f[0]])));
    }
    return dev;
  };
  for (int level = 0; deviation() > chord_tolerance; ++level) {
    if (level >= 9) throw InvalidInputError("make_sphere: chord_tolerance too small");
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      V.push_back((V[a] + V[b]).normalized() * radius);
      const int id = static_cast<int>(V.size()) - 1;
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<int, 3>> G;
    G.reserve(4 * F.size());
    for (const auto& f : F) {
      const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      G.push_back({f[0], a, c});
      G.push_back({f[1], b, a});
      G.push_back({f[2], c, b});
      G.push_back({a, b, c});
    }
    F.swap(G);
  }
  ShapeModel m;
  m.name = "sphere";
  m.mesh.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) m.mesh.V.row(static_cast<Eigen::Index>(i)) = V[i].transpose();
  m.mesh.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i)
    for (int c = 0; c < 3; ++c) m.mesh.F(static_cast<Eigen::Index>(i), c) = F[i][static_cast<std::size_t>(c)];
  return m;
}

}  // namespace rfeps::gt
