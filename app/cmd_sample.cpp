// `rfeps sample --mesh MESH --n N --noise LEVEL --seed S [--acquisition JSON] [--views FILE] --out CLOUD`
#include "acquisition/acquisition.h"
#include "app/commands.h"
#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/io.h"
#include "gt/sampling.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

namespace rfeps::app {

namespace {

// --acquisition: inline JSON (starts with '{') or a file holding it.
nlohmann::json acquisition_json(const std::string& arg) {
  std::string text = arg;
  std::string where = "--acquisition";
  if (arg.empty() || arg.front() != '{') {
    std::ifstream f(arg);
    if (!f) throw IoError(arg + ": cannot read the --acquisition file");
    std::stringstream ss;
    ss << f.rdbuf();
    text = ss.str();
    where = arg;
  }
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InvalidInputError(where + ": not valid JSON: " + e.what());
  }
}

}  // namespace

Command add_sample_command(CLI::App& app) {
  struct Opts {
    std::string mesh, out, acquisition, views;
    std::size_t n = 50000;
    double noise = 0.0;
    std::uint64_t seed = 1;
    bool no_normals = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "sample", "Sample a mesh uniformly by area (exact face normals) and add Gaussian noise; or acquire it as a "
                "virtual range scan, with outliers, uneven density or holes (--acquisition)");
  sub->add_option("--mesh", o->mesh, "Input mesh (.ply/.off/.obj/.stl)")->required();
  sub->add_option("--n", o->n, "Number of samples")->capture_default_str()->check(CLI::Range(std::size_t(1), std::size_t(1) << 32));
  sub->add_option("--noise", o->noise,
                  "Gaussian noise sigma as a fraction of the bounding-box diagonal (0.005 = 0.5%), added on top")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--seed", o->seed, "Random seed")->capture_default_str();
  sub->add_option("--acquisition", o->acquisition,
                  "Acquisition model: JSON text such as '{\"kind\": \"scan\", \"views\": 6}' or a file holding it "
                  "(kinds uniform, scan, outliers, density, holes; configs/README.md, Acquisition)");
  sub->add_option("--views", o->views,
                  "With --acquisition: also write a text file with one line per point: view (-1: none), sensor "
                  "direction x y z (0 0 0: none), outlier (0/1)");
  sub->add_flag("--no-normals", o->no_normals, "Do not write normals");
  sub->add_option("--out", o->out, "Output cloud (.ply/.xyz/.xyzn)")->required();
  return {sub, [o] {
            if (!o->views.empty() && o->acquisition.empty()) throw InvalidInputError("--views needs --acquisition");
            const TriangleMesh mesh = read_mesh(o->mesh);
            PointCloud cloud;
            acquisition::AcquiredCloud a;
            if (!o->acquisition.empty()) {
              const acquisition::AcquisitionSpec spec =
                  acquisition::parse_acquisition(acquisition_json(o->acquisition), "--acquisition");
              a = acquisition::acquire(mesh, o->n, spec, o->seed);
              cloud = std::move(a.cloud);
            } else {
              gt::SurfaceSamples s = gt::sample_surface(mesh, o->n, o->seed);
              cloud.P = std::move(s.P);
              cloud.N = std::move(s.N);
            }
            const double sigma = gt::noise_sigma(o->noise, mesh.V);
            if (sigma > 0) gt::add_gaussian_noise(cloud.P, sigma, o->seed ^ 0x6e6f697365ULL);
            if (o->no_normals) cloud.N.resize(0, 3);
            std::vector<OutputFile> files = {{o->out, [&](const std::string& p) { write_point_cloud(p, cloud); }}};
            if (!o->views.empty())
              files.push_back({o->views, [&](const std::string& p) {
                                 std::ostringstream t;
                                 t.precision(17);
                                 for (Eigen::Index i = 0; i < cloud.P.rows(); ++i) {
                                   const std::size_t k = static_cast<std::size_t>(i);
                                   t << a.view[k];
                                   for (int c = 0; c < 3; ++c) t << ' ' << (a.sensor.rows() ? a.sensor(i, c) : 0.0);
                                   t << ' ' << int(a.outlier.empty() ? 0 : a.outlier[k]) << '\n';
                                 }
                                 write_text_atomic(p, t.str());
                               }});
            write_all_or_nothing(files);
            std::cout << cloud.P.rows() << " points of " << o->mesh
                      << (o->acquisition.empty() ? std::string(" (area-uniform)") : " (" + a.stats.dump() + ")")
                      << ", noise sigma " << sigma << " -> " << o->out << '\n';
          }};
}

}  // namespace rfeps::app
