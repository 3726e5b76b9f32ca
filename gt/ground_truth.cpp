#include "gt/features.h"

#include "core/errors.h"
#include "core/io.h"

#include <filesystem>
#include <sstream>

namespace rfeps::gt {

GroundTruth load_ground_truth(const std::string& mesh_path, double threshold_deg) {
  if (!(threshold_deg >= 0 && threshold_deg < 180))
    throw InvalidInputError("load_ground_truth: threshold_deg must be in [0, 180), got " +
                            std::to_string(threshold_deg));
  GroundTruth gt;
  gt.mesh = read_mesh(mesh_path);
  for (const auto& cand : abc_feature_candidates(mesh_path)) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(cand, ec)) {
      gt.features = read_abc_features(cand, gt.mesh);
      gt.feature_source = "abc_yml:" + cand;
      return gt;
    }
  }
  gt.features = dihedral_features(gt.mesh, threshold_deg);
  std::ostringstream s;
  s << "dihedral:" << threshold_deg;
  gt.feature_source = s.str();
  return gt;
}

}  // namespace rfeps::gt
