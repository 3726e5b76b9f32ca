#pragma once
/// \file preview.h
/// The preview sheet of one case (rfeps run's preview.png): the input cloud, the consolidated
/// cloud coloured by label, the mesh with its feature lines, and, with a ground truth, the error
/// map; all from the iso view, framed on the ground truth's bounding box (else the input's).

#include "core/types.h"
#include "render/image.h"

#include <string>

namespace rfeps::render {

/// Tiles of tile_width x tile_height, two columns. `gt` may be null (then three tiles).
Image preview_sheet(const PointCloud& input, const PointCloud& consolidated, const TriangleMesh& mesh,
                    const FeatureCurves& feature_lines, const TriangleMesh* gt, int tile_width = 400,
                    int tile_height = 300);

/// The preview of a case folder `dir` that holds consolidated.ply, mesh.ply and, where the method
/// draws them, feature_lines.obj: preview_sheet of those and `input` (and `gt`, may be null),
/// written to dir/preview.png atomically. Throws (IoError, InvalidInputError) naming the file.
void write_preview(const std::string& dir, const PointCloud& input, const TriangleMesh* gt);

}  // namespace rfeps::render
