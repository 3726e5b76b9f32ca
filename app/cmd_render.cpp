// `rfeps render (--mesh MESH | --points CLOUD) [--features CURVES] [--gt MESH] [--colour C]
//  [--view V] [--width W] [--height H] [--background B] [--frame FILE] --out PNG`:
// a headless picture (render/render.h). With --mesh and --gt: the error map. --frame fixes the
// framing to another file's bounding box (default: the ground truth's, else the subject's), so
// that the pictures of one case line up. --view sheet: iso, front and top side by side.
#include "app/commands.h"
#include "core/errors.h"
#include "core/io.h"
#include "render/render.h"

#include <iostream>
#include <memory>

namespace rfeps::app {

namespace {

// The points of a framing file: a mesh's vertices, else a cloud's points (read_mesh refuses files
// without faces).
Points frame_points_of(const std::string& path) {
  try {
    return read_mesh(path).V;
  } catch (const InvalidInputError&) {
    return read_point_cloud(path).P;
  }
}

}  // namespace

Command add_render_command(CLI::App& app) {
  struct Opts {
    std::string mesh, points, features, gt, frame, out;
    std::string colour = "label", view = "iso", background = "white";
    int width = 800, height = 600;
    double splat = 0, error_max = 0;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "render", "Headless PNG picture of a mesh (with feature lines, or as an error map against a ground truth) "
                "or of a point cloud (splats coloured by label or normal)");
  auto* mesh_opt = sub->add_option("--mesh", o->mesh, "Mesh to draw (.ply/.off/.obj/.stl)");
  auto* points_opt = sub->add_option("--points", o->points, "Point cloud to draw (.ply/.xyz/.xyzn/.pwn)");
  mesh_opt->excludes(points_opt);
  sub->add_option("--features", o->features, "Feature lines (polyline OBJ) drawn over the mesh")->needs(mesh_opt);
  sub->add_option("--gt", o->gt, "Ground-truth mesh: colours the mesh by the distance of its vertices to it")
      ->needs(mesh_opt);
  sub->add_option("--error-max", o->error_max,
                  "Error map: distance (units of the GT's diagonal) at the top of the colour bar (0: the "
                  "99th percentile of the vertex distances)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1e9));
  sub->add_option("--colour", o->colour, "Point colours: label (0 off-edge grey, 1 edge zone orange, 2 edge point "
                                          "blue), normal, or plain")
      ->capture_default_str();
  sub->add_option("--splat", o->splat, "Splat radius in pixels (0: from the point density)")->capture_default_str();
  sub->add_option("--view", o->view, "Camera: iso, front, top, side, or sheet (iso, front and top side by side)")
      ->capture_default_str();
  sub->add_option("--width", o->width, "Width of one view in pixels")->capture_default_str()->check(CLI::Range(1, 16384));
  sub->add_option("--height", o->height, "Height of one view in pixels")->capture_default_str()->check(CLI::Range(1, 16384));
  sub->add_option("--background", o->background, "white, black, grey or #rrggbb")->capture_default_str();
  sub->add_option("--frame", o->frame,
                  "Frame on this file's bounding box (mesh or cloud; default: --gt, else the subject)");
  sub->add_option("--out", o->out, "Output PNG")->required();
  return {sub, [o] {
            if (o->mesh.empty() && o->points.empty()) throw InvalidInputError("render: give --mesh MESH or --points CLOUD");
            render::Style style;
            style.background = render::parse_colour(o->background, "render: --background");
            const bool sheet = o->view == "sheet";
            const render::View first = sheet ? render::View::Iso : render::parse_view(o->view);
            TriangleMesh mesh, gt;
            PointCloud cloud;
            FeatureCurves features;
            render::PointColour colour = render::PointColour::Plain;
            if (!o->mesh.empty()) {
              mesh = read_mesh(o->mesh);
              if (mesh.F.rows() == 0) throw InvalidInputError(o->mesh + ": the mesh has no faces");
              if (!o->features.empty()) features = read_feature_curves(o->features);
              if (!o->gt.empty()) gt = read_mesh(o->gt);
            } else {
              cloud = read_point_cloud(o->points);
              if (cloud.size() == 0) throw InvalidInputError(o->points + ": no points");
              colour = render::parse_point_colour(o->colour);
              if (colour == render::PointColour::Label && !cloud.has_labels())
                throw InvalidInputError(o->points + ": --colour label needs a 'label' vertex property (a consolidated cloud)");
              if (colour == render::PointColour::Normal && !cloud.has_normals())
                throw InvalidInputError(o->points + ": --colour normal needs normals");
            }
            Points frame_points;
            if (!o->frame.empty())
              frame_points = frame_points_of(o->frame);
            else
              frame_points = !o->gt.empty() ? gt.V : (!o->mesh.empty() ? mesh.V : cloud.P);
            if (frame_points.rows() == 0) throw InvalidInputError((o->frame.empty() ? o->out : o->frame) + ": nothing to frame on");
            const render::Framing framing = render::framing_of(frame_points);
            render::VertexColours err;
            if (!o->gt.empty()) err = render::error_values(mesh, gt, o->error_max);
            std::vector<render::Image> tiles;
            const std::vector<render::View> views =
                sheet ? std::vector<render::View>{render::View::Iso, render::View::Front, render::View::Top}
                      : std::vector<render::View>{first};
            for (render::View v : views) {
              const render::Camera cam = render::make_camera(v, framing, o->width, o->height);
              render::Image img = !o->mesh.empty()
                                      ? render::render_mesh(mesh, cam, style, o->gt.empty() ? nullptr : &err,
                                                            o->features.empty() ? nullptr : &features)
                                      : render::render_points(cloud, cam, colour, style, o->splat);
              if (!o->gt.empty()) render::draw_colour_bar(img, err.min, err.max, "distance / GT diagonal", err.clipped);
              if (sheet) render::draw_caption(img, render::view_name(v));
              tiles.push_back(std::move(img));
            }
            const render::Image out = sheet ? render::sheet(tiles, 3, style.background) : tiles[0];
            render::write_png(o->out, out);
            std::cout << "rfeps render -> " << o->out << " (" << out.width << " x " << out.height << ")\n";
          }};
}

}  // namespace rfeps::app
