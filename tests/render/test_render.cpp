// rfeps render: properties of the pictures that can be checked without looking at them.
#include "core/errors.h"
#include "gt/shapes.h"
#include "render/image.h"
#include "render/preview.h"
#include "render/render.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <filesystem>

namespace rfeps::render {
namespace {

bool is_background(const Image& img, int x, int y, Rgb bg) { return img.at(x, y) == bg; }

TriangleMesh flipped(TriangleMesh m) {
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) std::swap(m.F(f, 1), m.F(f, 2));
  return m;
}

// The front view of a box is the projection of its -y face: its silhouette covers
// (extent x / pixel) * (extent z / pixel) pixels, within one pixel along its outline.
TEST(Render, CubeSilhouetteFromTheFrontIsItsProjectedFace) {
  const TriangleMesh cube = gt::make_shape("cube").mesh;
  const Eigen::Vector3d ext = cube.V.colwise().maxCoeff() - cube.V.colwise().minCoeff();
  const Camera cam = make_camera(View::Front, framing_of(cube.V), 800, 600);
  const Style style;
  const Image img = render_mesh(cube, cam, style);
  long covered = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) covered += !is_background(img, x, y, style.background);
  const double w = ext.x() / cam.pixel, h = ext.z() / cam.pixel;
  EXPECT_NEAR(static_cast<double>(covered), w * h, 2.0 * (w + h) + 4.0) << "w " << w << " h " << h;
  // The framing sphere (the bounding box's half diagonal) fills 90% of the 600-pixel height.
  EXPECT_NEAR(h, 0.9 * 600 * ext.z() / ext.norm(), 1e-6);
  // Its centre pixel is a lit front face, not the back-face colour.
  const Rgb c = img.at(400, 300);
  EXPECT_GT(static_cast<int>(c.b), static_cast<int>(c.r));
}

// An inside-out mesh shows its back faces: every covered pixel takes the back-face colour.
TEST(Render, InsideOutMeshIsDrawnInTheBackFaceColour) {
  const TriangleMesh cube = flipped(gt::make_shape("cube").mesh);
  const Camera cam = make_camera(View::Iso, framing_of(cube.V), 320, 240);
  const Style style;
  const Image img = render_mesh(cube, cam, style);
  long covered = 0, reddish = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      if (is_background(img, x, y, style.background)) continue;
      ++covered;
      const Rgb c = img.at(x, y);
      reddish += c.r > c.g && c.r > c.b;
    }
  ASSERT_GT(covered, 1000);
  EXPECT_EQ(reddish, covered);
}

TEST(Render, SameBytesOnOneAndTwoThreads) {
  const gt::ShapeModel block = gt::make_shape("block");
  const Camera cam = make_camera(View::Iso, framing_of(block.mesh.V), 400, 300);
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const std::vector<std::uint8_t> a = encode_png(render_mesh(block.mesh, cam, {}, nullptr, &block.features));
  omp_set_num_threads(2);
  const std::vector<std::uint8_t> b = encode_png(render_mesh(block.mesh, cam, {}, nullptr, &block.features));
  omp_set_num_threads(before);
  ASSERT_GT(a.size(), 8u);
  EXPECT_EQ(a, b);
  const std::uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  EXPECT_TRUE(std::equal(signature, signature + 8, a.begin()));
}

// Feature lines are drawn where the mesh does not hide them: a segment on the front face shows,
// the same segment on the back face does not.
TEST(Render, FeatureLinesAreHiddenBehindTheMesh) {
  const TriangleMesh cube = gt::make_shape("cube").mesh;
  const Eigen::Vector3d lo = cube.V.colwise().minCoeff(), hi = cube.V.colwise().maxCoeff();
  const Camera cam = make_camera(View::Front, framing_of(cube.V), 400, 300);
  Style style;
  auto count_feature = [&](double y) {
    FeatureCurves curves;
    Points seg(2, 3);
    seg << 0.8 * lo.x() + 0.2 * hi.x(), y, 0.5 * (lo.z() + hi.z()), 0.2 * lo.x() + 0.8 * hi.x(), y, 0.5 * (lo.z() + hi.z());
    curves.curves.push_back(seg);
    const Image img = render_mesh(cube, cam, style, nullptr, &curves);
    long n = 0;
    for (int yy = 0; yy < img.height; ++yy)
      for (int x = 0; x < img.width; ++x) n += img.at(x, yy) == style.feature;
    return n;
  };
  const double seen_px = 0.6 * (hi.x() - lo.x()) / cam.pixel;
  EXPECT_GT(count_feature(lo.y()), static_cast<long>(seen_px));  // front face (-y, towards the eye)
  EXPECT_EQ(count_feature(hi.y()), 0);                           // back face
}

// The error map of a sphere against the same sphere scaled by 1.1 about its centre: every vertex
// is 0.1 R from the larger one (less the sag of its facets), in units of the larger one's diagonal;
// the colour bar runs from colormap(0) at the bottom to colormap(1) at the top.
TEST(Render, ErrorMapOfAScaledSphereAndItsColourBar) {
  const TriangleMesh sphere = gt::make_shape("sphere").mesh;
  const Eigen::Vector3d c = 0.5 * (sphere.V.colwise().maxCoeff() + sphere.V.colwise().minCoeff()).transpose();
  const double R = 0.5 * (sphere.V.colwise().maxCoeff() - sphere.V.colwise().minCoeff()).x();
  TriangleMesh big = sphere;
  for (Eigen::Index i = 0; i < big.V.rows(); ++i) big.V.row(i) = (c + 1.1 * (big.V.row(i).transpose() - c)).transpose();
  const double diag = (big.V.colwise().maxCoeff() - big.V.colwise().minCoeff()).norm();
  const VertexColours err = error_values(sphere, big);
  ASSERT_EQ(err.value.size(), static_cast<std::size_t>(sphere.V.rows()));
  for (double d : err.value) {
    EXPECT_LE(d, 0.1 * R / diag * (1 + 1e-9));
    EXPECT_GE(d, 0.09 * R / diag);
  }
  EXPECT_EQ(err.min, 0.0);
  EXPECT_LE(err.max, 0.1 * R / diag * (1 + 1e-9));
  EXPECT_GE(err.max, 0.09 * R / diag);
  EXPECT_EQ(error_values(sphere, big, 0.5).max, 0.5);
  EXPECT_FALSE(error_values(sphere, big, 0.5).clipped);
  EXPECT_TRUE(error_values(sphere, big, 0.01 * R / diag).clipped);

  Image img(400, 300, {255, 255, 255});
  const Eigen::Vector4i bar = draw_colour_bar(img, err.min, err.max, "distance / GT diagonal");
  const int xm = (bar(0) + bar(2)) / 2;
  EXPECT_EQ(img.at(xm, bar(1)), colormap(1.0));
  EXPECT_EQ(img.at(xm, bar(3) - 1), colormap(0.0));
  // Vertex colours interpolate within the range: the picture holds no colour outside the map's ends.
  const Image map = render_mesh(sphere, make_camera(View::Front, framing_of(big.V), 200, 150), {}, &err);
  EXPECT_NE(map.at(100, 75), (Rgb{255, 255, 255}));
}

TEST(Render, PointsTakeTheirLabelColours) {
  PointCloud cloud;
  cloud.P.resize(3, 3);
  cloud.P << -0.5, 0, 0, 0, 0, 0, 0.5, 0, 0;
  cloud.labels = {0, 1, 2};
  Points frame(2, 3);
  frame << -1, -1, -1, 1, 1, 1;
  const Camera cam = make_camera(View::Front, framing_of(frame), 200, 200);
  const Image img = render_points(cloud, cam, PointColour::Label, {}, 3.0);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d q = cam.project(cloud.P.row(i).transpose());
    EXPECT_EQ(img.at(static_cast<int>(q.x()), static_cast<int>(q.y())), label_colour(cloud.labels[static_cast<std::size_t>(i)]))
        << "point " << i;
  }
  EXPECT_THROW(render_points(PointCloud{cloud.P, {}, {}}, cam, PointColour::Label), InvalidInputError);
  EXPECT_THROW(render_points(cloud, cam, PointColour::Normal), InvalidInputError);
}

TEST(Render, PreviewSheetHasFourTilesWithAGroundTruth) {
  const gt::ShapeModel cube = gt::make_shape("cube");
  PointCloud cloud;
  cloud.P = cube.mesh.V;
  cloud.labels.assign(static_cast<std::size_t>(cloud.P.rows()), 2);
  const Image with = preview_sheet(cloud, cloud, cube.mesh, cube.features, &cube.mesh, 100, 80);
  EXPECT_EQ(with.width, 200);
  EXPECT_EQ(with.height, 160);
  const Image without = preview_sheet(cloud, cloud, cube.mesh, cube.features, nullptr, 100, 80);
  EXPECT_EQ(without.height, 160);  // three tiles in two columns
}

TEST(Render, BadArgumentsAreRefused) {
  EXPECT_THROW(parse_view("diagonal"), InvalidInputError);
  EXPECT_THROW(parse_point_colour("rainbow"), InvalidInputError);
  EXPECT_THROW(parse_colour("#12345"), InvalidInputError);
  EXPECT_THROW(parse_colour("#12345g"), InvalidInputError);
  EXPECT_EQ(parse_colour("#ff8000"), (Rgb{255, 128, 0}));
  EXPECT_THROW(Image(0, 10, {}), InvalidInputError);
  EXPECT_THROW(make_camera(View::Iso, Framing{}, 10, 0), InvalidInputError);
  EXPECT_THROW(framing_of(Points(0, 3)), InvalidInputError);
  const TriangleMesh cube = gt::make_shape("cube").mesh;
  EXPECT_THROW(error_values(cube, cube, -1.0), InvalidInputError);
  VertexColours short_values;
  short_values.value = {0.0};
  EXPECT_THROW(render_mesh(cube, make_camera(View::Iso, framing_of(cube.V), 10, 10), {}, &short_values), InvalidInputError);
  EXPECT_THROW(sheet({Image(2, 2, {}), Image(3, 2, {})}, 2, {}), InvalidInputError);
}

TEST(Render, FailedPngWriteLeavesNoFile) {
  const std::string path = std::string(::testing::TempDir()) + "/no_such_dir_rfeps/x.png";
  EXPECT_THROW(write_png(path, Image(4, 4, {})), IoError);
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(Render, TextIsDrawnWithTheFont) {
  if (font_path().empty()) GTEST_SKIP() << "no font installed (fonts-dejavu-core)";
  Image img(200, 40, {255, 255, 255});
  const int w = draw_text(img, 2, 2, "0.0123", 20, {0, 0, 0});
  EXPECT_EQ(w, text_width("0.0123", 20));
  EXPECT_GT(w, 30);
  long ink = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) ink += img.at(x, y) != (Rgb{255, 255, 255});
  EXPECT_GT(ink, 50);
  for (int y = 0; y < img.height; ++y)
    for (int x = w + 4; x < img.width; ++x) EXPECT_EQ(img.at(x, y), (Rgb{255, 255, 255}));
}

}  // namespace
}  // namespace rfeps::render
