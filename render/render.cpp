#include "render/render.h"

#include "core/errors.h"
#include "core/normalize.h"
#include "eval/closest_point.h"
#include "render/raycast.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace rfeps::render {

View parse_view(const std::string& name) {
  if (name == "iso") return View::Iso;
  if (name == "front") return View::Front;
  if (name == "top") return View::Top;
  if (name == "side") return View::Side;
  throw InvalidInputError("view: expected iso, front, top or side, got '" + name + "'");
}

std::string view_name(View v) {
  switch (v) {
    case View::Iso: return "iso";
    case View::Front: return "front";
    case View::Top: return "top";
    case View::Side: return "side";
  }
  return "iso";
}

Framing framing_of(const Points& X) {
  if (X.rows() == 0) throw InvalidInputError("framing: no points");
  if (!X.allFinite()) throw InvalidInputError("framing: points are not finite");
  Eigen::Vector3d lo, hi;
  bounding_box(X, lo, hi);
  Framing f;
  f.center = 0.5 * (lo + hi);
  f.radius = 0.5 * (hi - lo).norm();
  if (!(f.radius > 0)) f.radius = 1.0;
  return f;
}

Eigen::Vector3d Camera::pixel_origin(double x, double y) const {
  return center + toward_eye * depth + right * ((x - 0.5 * width) * pixel) - up * ((y - 0.5 * height) * pixel);
}

Eigen::Vector3d Camera::project(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = p - center;
  return {0.5 * width + d.dot(right) / pixel, 0.5 * height - d.dot(up) / pixel, depth - d.dot(toward_eye)};
}

Camera make_camera(View view, const Framing& framing, int width, int height) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw InvalidInputError("camera: width and height must be within 1..16384, got " + std::to_string(width) + " x " +
                            std::to_string(height));
  Camera c;
  c.center = framing.center;
  c.width = width;
  c.height = height;
  Eigen::Vector3d eye = Eigen::Vector3d::UnitZ(), up = Eigen::Vector3d::UnitZ();
  switch (view) {
    case View::Front: eye = -Eigen::Vector3d::UnitY(); break;
    case View::Top:
      eye = Eigen::Vector3d::UnitZ();
      up = Eigen::Vector3d::UnitY();
      break;
    case View::Side: eye = Eigen::Vector3d::UnitX(); break;
    case View::Iso: eye = Eigen::Vector3d(1, -1, 1).normalized(); break;
  }
  c.toward_eye = eye;
  c.right = up.cross(eye).normalized();
  c.up = eye.cross(c.right).normalized();
  c.pixel = 2.0 * framing.radius / (0.9 * std::min(width, height));
  c.depth = 2.0 * framing.radius;
  return c;
}

namespace {

Rgb scale(Rgb c, double s) {
  auto f = [s](std::uint8_t v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v * s, 0.0, 255.0))); };
  return {f(c.r), f(c.g), f(c.b)};
}

// Headlight slightly above and left of the eye.
Eigen::Vector3d light_of(const Camera& c) { return (c.toward_eye + 0.35 * c.up - 0.25 * c.right).normalized(); }

// Depth buffer tolerance for overlays: a line or splat on the surface is not hidden by it.
double depth_tolerance(const Camera& c) { return 2.5 * c.pixel; }

// A filled disc of radius r (pixels) at (x, y), with depth test against `zbuf` (updated when
// `write_depth`).
void disc(Image& img, std::vector<float>* zbuf, double x, double y, double z, double r, Rgb colour, double tol,
          bool write_depth) {
  const int x0 = static_cast<int>(std::floor(x - r)), x1 = static_cast<int>(std::ceil(x + r));
  const int y0 = static_cast<int>(std::floor(y - r)), y1 = static_cast<int>(std::ceil(y + r));
  for (int py = y0; py <= y1; ++py)
    for (int px = x0; px <= x1; ++px) {
      if (!img.inside(px, py)) continue;
      const double dx = px + 0.5 - x, dy = py + 0.5 - y;
      if (dx * dx + dy * dy > r * r) continue;
      const std::size_t i = static_cast<std::size_t>(py) * static_cast<std::size_t>(img.width) + static_cast<std::size_t>(px);
      if (zbuf) {
        if (z > (*zbuf)[i] + tol) continue;
        if (write_depth) (*zbuf)[i] = static_cast<float>(z);
      }
      img.set(px, py, colour);
    }
}

}  // namespace

Image render_mesh(const TriangleMesh& mesh, const Camera& camera, const Style& style, const VertexColours* colours,
                  const FeatureCurves* features) {
  mesh.validate("render: mesh");
  if (colours && colours->value.size() != static_cast<std::size_t>(mesh.V.rows()))
    throw InvalidInputError("render: " + std::to_string(colours->value.size()) + " vertex values for " +
                            std::to_string(mesh.V.rows()) + " vertices");
  const Hits hits = cast_rays(mesh, camera);
  Image img(camera.width, camera.height, style.background);
  const Eigen::Vector3d light = light_of(camera);
  const double range = colours ? colours->max - colours->min : 1.0;
#pragma omp parallel for schedule(static)
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * static_cast<std::size_t>(camera.width) + static_cast<std::size_t>(x);
      const int f = hits.face[i];
      if (f < 0) continue;
      const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
      Eigen::Vector3d n = (b - a).cross(c - a);
      const double len = n.norm();
      n = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d(camera.toward_eye);
      const bool front = n.dot(camera.toward_eye) >= 0;
      if (!front) n = -n;
      const double shade = 0.35 + 0.65 * std::max(0.0, n.dot(light));
      Rgb base = front ? style.front : style.back;
      if (colours) {
        const double u = hits.u[i], v = hits.v[i];
        const double val = (1 - u - v) * colours->value[static_cast<std::size_t>(mesh.F(f, 0))] +
                           u * colours->value[static_cast<std::size_t>(mesh.F(f, 1))] +
                           v * colours->value[static_cast<std::size_t>(mesh.F(f, 2))];
        base = colormap(range > 0 ? (val - colours->min) / range : 0.0);
      }
      img.set(x, y, scale(base, colours ? 0.55 + 0.45 * shade : shade));
    }
  if (features) {
    std::vector<float> zbuf = hits.depth;
    const double tol = depth_tolerance(camera), r = 0.5 * style.feature_width;
    for (const Points& curve : features->curves)
      for (Eigen::Index k = 0; k + 1 < curve.rows(); ++k) {
        const Eigen::Vector3d p = camera.project(curve.row(k).transpose()), q = camera.project(curve.row(k + 1).transpose());
        const double len = std::hypot(q.x() - p.x(), q.y() - p.y());
        const int steps = std::max(1, static_cast<int>(std::ceil(len / 0.5)));
        for (int s = 0; s <= steps; ++s) {
          const Eigen::Vector3d m = p + (q - p) * (static_cast<double>(s) / steps);
          disc(img, &zbuf, m.x(), m.y(), m.z(), r, style.feature, tol, false);
        }
      }
  }
  return img;
}

PointColour parse_point_colour(const std::string& name) {
  if (name == "label") return PointColour::Label;
  if (name == "normal") return PointColour::Normal;
  if (name == "plain") return PointColour::Plain;
  throw InvalidInputError("point colour: expected label, normal or plain, got '" + name + "'");
}

Rgb label_colour(std::uint8_t label) {
  switch (label) {
    case 1: return {240, 140, 20};  // edge zone
    case 2: return {30, 90, 220};   // generated edge point
    default: return {170, 170, 170};
  }
}

Image render_points(const PointCloud& cloud, const Camera& camera, PointColour colour, const Style& style,
                    double radius_px) {
  cloud.validate("render: points");
  if (colour == PointColour::Label && !cloud.has_labels())
    throw InvalidInputError("render: --colour label needs a point cloud with a 'label' property");
  if (colour == PointColour::Normal && !cloud.has_normals())
    throw InvalidInputError("render: --colour normal needs a point cloud with normals");
  if (!(radius_px >= 0) || !std::isfinite(radius_px)) throw InvalidInputError("render: splat radius must be >= 0");
  Image img(camera.width, camera.height, style.background);
  const auto n = static_cast<std::size_t>(cloud.size());
  if (n == 0) return img;
  if (radius_px == 0)
    radius_px = std::clamp(0.6 * std::sqrt(static_cast<double>(camera.width) * camera.height / static_cast<double>(n)), 1.0, 4.0);
  std::vector<float> zbuf(static_cast<std::size_t>(camera.width) * static_cast<std::size_t>(camera.height),
                          std::numeric_limits<float>::infinity());
  const Eigen::Vector3d light = light_of(camera);
  // Generated edge points last, so that they stay visible on the surface they lie on.
  std::vector<std::size_t> order;
  order.reserve(n);
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t i = 0; i < n; ++i) {
      const bool edge = cloud.has_labels() && cloud.labels[i] == static_cast<std::uint8_t>(PointLabel::EdgePoint);
      if (edge == (pass == 1)) order.push_back(i);
    }
  for (std::size_t i : order) {
    const Eigen::Vector3d q = camera.project(cloud.P.row(static_cast<Eigen::Index>(i)).transpose());
    Rgb c{150, 150, 150};
    double shade = 1.0;
    if (cloud.has_normals()) {
      const Eigen::Vector3d nn = cloud.N.row(static_cast<Eigen::Index>(i)).transpose();
      shade = 0.4 + 0.6 * std::abs(nn.dot(light));
      if (colour == PointColour::Normal) {
        c = {static_cast<std::uint8_t>(std::lround(std::clamp(127.5 * (nn.dot(camera.right) + 1), 0.0, 255.0))),
             static_cast<std::uint8_t>(std::lround(std::clamp(127.5 * (nn.dot(camera.up) + 1), 0.0, 255.0))),
             static_cast<std::uint8_t>(std::lround(std::clamp(127.5 * (nn.dot(camera.toward_eye) + 1), 0.0, 255.0)))};
        shade = 1.0;
      }
    }
    if (colour == PointColour::Label) c = label_colour(cloud.labels[i]);
    disc(img, &zbuf, q.x(), q.y(), q.z(), radius_px, scale(c, shade), 0.0, true);  // nearest splat wins
  }
  return img;
}

VertexColours error_values(const TriangleMesh& mesh, const TriangleMesh& gt, double top) {
  mesh.validate("render: mesh");
  if (!(top >= 0) || !std::isfinite(top)) throw InvalidInputError("render: the error map's top must be >= 0");
  const eval::ClosestPointIndex index(gt, "render: ground truth");
  const double diag = bounding_box_diagonal(gt.V);
  VertexColours v;
  v.value = index.distances(mesh.V);
  for (double& d : v.value) d /= diag > 0 ? diag : 1.0;
  v.min = 0;
  if (top > 0) {
    v.max = top;
  } else if (!v.value.empty()) {
    std::vector<double> sorted = v.value;
    const std::size_t k = std::min(sorted.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(sorted.size())));
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
    v.max = sorted[k];
  }
  if (!(v.max > 0)) v.max = 1e-12;
  v.clipped = std::any_of(v.value.begin(), v.value.end(), [&](double d) { return d > v.max; });
  return v;
}

namespace {
std::string format_value(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}
}  // namespace

Eigen::Vector4i draw_colour_bar(Image& image, double min, double max, const std::string& title, bool clipped) {
  const int px = std::max(10, image.height / 40);
  const int bar_w = std::max(8, image.width / 60);
  const std::string top = (clipped ? ">= " : "") + format_value(max);
  const int label_w = std::max(text_width(top, px), text_width(format_value(min), px));
  const int x1 = image.width - std::max(6, image.width / 100) - label_w - 4, x0 = x1 - bar_w;
  const int y0 = 2 * px + 8, y1 = image.height - px - 8;
  for (int y = y0; y < y1; ++y) {
    const double t = y1 - 1 > y0 ? static_cast<double>(y1 - 1 - y) / (y1 - 1 - y0) : 0.0;
    for (int x = x0; x < x1; ++x) image.set(x, y, colormap(t));
  }
  const Rgb ink{30, 30, 30};
  draw_text(image, x1 + 4, y0 - px / 2, top, px, ink);
  draw_text(image, x1 + 4, y1 - px, format_value(min), px, ink);
  const int tw = text_width(title, px);
  draw_text(image, std::max(0, image.width - tw - 6), 4, title, px, ink);
  return {x0, y0, x1, y1};
}

void draw_caption(Image& image, const std::string& text) {
  draw_text(image, 6, 4, text, std::max(10, image.height / 30), {30, 30, 30});
}

}  // namespace rfeps::render
