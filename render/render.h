#pragma once
/// \file render.h
/// Headless pictures of rfeps' subjects (issue 21): a shaded mesh with its feature lines over it, a
/// point cloud as splats coloured by label or normal, and the error map (a mesh coloured by the
/// distance of its vertices to the ground truth, with a colour bar). Orthographic cameras at fixed
/// presets around a framing sphere, so that every picture of one case (framed by the same sphere)
/// lines up. Meshes are ray cast with Embree (render/raycast.cpp, the only file that includes it);
/// every pixel is computed independently and splats and lines are drawn in input order, so the
/// bytes do not depend on the number of threads.

#include "core/types.h"
#include "render/image.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace rfeps::render {

enum class View { Iso, Front, Top, Side };

/// "iso", "front", "top" or "side"; throws InvalidInputError otherwise.
View parse_view(const std::string& name);
std::string view_name(View v);

/// The sphere a picture is framed on: the centre and half diagonal of a bounding box.
struct Framing {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 1.0;
};

/// The framing of the bounding box of `X` (throws InvalidInputError when X is empty or not finite).
Framing framing_of(const Points& X);

/// An orthographic camera: pixel (x, y) (centre at x + 0.5, y + 0.5, y downwards) sees along
/// -`toward_eye` through center + ((x + 0.5) - width / 2) * pixel right - ((y + 0.5) - height / 2)
/// * pixel up.
struct Camera {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d toward_eye = Eigen::Vector3d::UnitZ(), right = Eigen::Vector3d::UnitX(), up = Eigen::Vector3d::UnitY();
  double pixel = 1.0;  ///< world length of one pixel
  double depth = 2.0;  ///< distance of the image plane from `center` towards the eye
  int width = 800, height = 600;
  /// The world point seen at the centre of pixel (x, y) on the image plane.
  Eigen::Vector3d pixel_origin(double x, double y) const;
  /// Image coordinates (x right, y down, in pixels) and depth along the view ray (from the image
  /// plane) of world point p.
  Eigen::Vector3d project(const Eigen::Vector3d& p) const;
};

/// The preset `view` fitted to `framing`: the framing sphere fills 90% of the shorter image side.
/// front looks along +y (z up), top along -z (y up), side along -x (z up), iso from (1, -1, 1)
/// (z up). Throws InvalidInputError unless 1 <= width, height <= 16384.
Camera make_camera(View view, const Framing& framing, int width, int height);

struct Style {
  Rgb background{255, 255, 255};
  Rgb front{176, 190, 210};    ///< front faces of a mesh
  Rgb back{214, 86, 72};       ///< back faces (inside out, or seen through a hole)
  Rgb feature{200, 20, 20};    ///< feature lines
  double feature_width = 2.0;  ///< pixels
};

/// Vertex values of a mesh mapped through colormap() over [min, max].
struct VertexColours {
  std::vector<double> value;  ///< #V
  double min = 0, max = 1;
  bool clipped = false;  ///< some values exceed max (they take colormap(1))
};

/// The mesh, shaded (headlight from above the eye), back faces in Style::back; with `colours`,
/// front and back faces take the colour map of the interpolated vertex values instead; with
/// `features`, the curves drawn over it where they are not hidden by the mesh. Throws
/// InvalidInputError on an invalid mesh or a value count that differs from #V.
Image render_mesh(const TriangleMesh& mesh, const Camera& camera, const Style& style = {},
                  const VertexColours* colours = nullptr, const FeatureCurves* features = nullptr);

enum class PointColour { Label, Normal, Plain };
/// "label", "normal" or "plain"; throws InvalidInputError otherwise.
PointColour parse_point_colour(const std::string& name);

/// Colours of the labels (PointLabel): off-edge grey, edge zone orange, generated edge point blue.
Rgb label_colour(std::uint8_t label);

/// The cloud as square-free round splats of `radius_px` pixels (0: from the point density,
/// clamp(0.6 sqrt(width height / #P), 1, 4)), nearest in front; Label needs labels, Normal needs
/// normals (throws InvalidInputError otherwise). With normals, Label and Plain splats are shaded by
/// |n . view|.
Image render_points(const PointCloud& cloud, const Camera& camera, PointColour colour, const Style& style = {},
                    double radius_px = 0);

/// The error map's values: the distance of each vertex of `mesh` to the surface of `gt` (Embree
/// closest points) in units of gt's bounding-box diagonal (the metrics' unit-diagonal convention).
/// The colour range is [0, top]: `top` > 0 as given, else the 99th percentile of the distances
/// (so that a few far vertices do not turn the rest into one colour); farther vertices take the
/// top colour. Throws InvalidInputError on an invalid mesh, a gt without faces, or top < 0.
VertexColours error_values(const TriangleMesh& mesh, const TriangleMesh& gt, double top = 0);

/// A vertical colour bar at the right edge: colormap(1) at its top (labelled `max`, with ">= "
/// when `clipped`), colormap(0) at its bottom (labelled `min`), `title` above it. Returns the bar's pixel rectangle (x0, y0,
/// x1, y1), inclusive-exclusive.
Eigen::Vector4i draw_colour_bar(Image& image, double min, double max, const std::string& title, bool clipped = false);

/// A caption in the top-left corner.
void draw_caption(Image& image, const std::string& text);

}  // namespace rfeps::render
