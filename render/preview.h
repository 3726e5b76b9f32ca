#pragma once
/// \file preview.h
/// The preview sheet of one case (rfeps run's preview.png): the input cloud, the consolidated
/// cloud coloured by label, the mesh with its feature lines, and, with a ground truth, the error
/// map; all from the iso view, framed on the ground truth's bounding box (else the input's).

#include "core/types.h"
#include "render/image.h"

namespace rfeps::render {

/// Tiles of tile_width x tile_height, two columns. `gt` may be null (then three tiles).
Image preview_sheet(const PointCloud& input, const PointCloud& consolidated, const TriangleMesh& mesh,
                    const FeatureCurves& feature_lines, const TriangleMesh* gt, int tile_width = 400,
                    int tile_height = 300);

}  // namespace rfeps::render
