#include "render/preview.h"

#include "core/io.h"
#include "render/render.h"

#include <filesystem>


namespace rfeps::render {

Image preview_sheet(const PointCloud& input, const PointCloud& consolidated, const TriangleMesh& mesh,
                    const FeatureCurves& feature_lines, const TriangleMesh* gt, int tile_width, int tile_height) {
  const Framing framing = framing_of(gt ? gt->V : input.P);
  const Camera cam = make_camera(View::Iso, framing, tile_width, tile_height);
  const Style style;
  std::vector<Image> tiles;
  tiles.push_back(render_points(input, cam, PointColour::Plain, style));
  draw_caption(tiles.back(), "input, " + std::to_string(input.size()) + " points");
  tiles.push_back(render_points(consolidated, cam, consolidated.has_labels() ? PointColour::Label : PointColour::Plain, style));
  draw_caption(tiles.back(), consolidated.has_labels() ? "consolidated: edge zone, edge points" : "consolidated");
  tiles.push_back(render_mesh(mesh, cam, style, nullptr, &feature_lines));
  draw_caption(tiles.back(), "mesh, " + std::to_string(feature_lines.size()) + " feature lines");
  if (gt) {
    const VertexColours err = error_values(mesh, *gt);
    tiles.push_back(render_mesh(mesh, cam, style, &err));
    draw_caption(tiles.back(), "error map");
    draw_colour_bar(tiles.back(), err.min, err.max, "distance / GT diagonal", err.clipped);
  }
  return sheet(tiles, 2, style.background);
}

void write_preview(const std::string& dir, const PointCloud& input, const TriangleMesh* gt) {
  const std::filesystem::path d(dir), lines = d / "feature_lines.obj";
  const FeatureCurves features = std::filesystem::exists(lines) ? read_feature_curves(lines.string()) : FeatureCurves{};
  write_png((d / "preview.png").string(),
            preview_sheet(input, read_point_cloud((d / "consolidated.ply").string()),
                          read_mesh((d / "mesh.ply").string()), features, gt));
}

}  // namespace rfeps::render
