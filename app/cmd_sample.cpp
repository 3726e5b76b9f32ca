// `rfeps sample --mesh MESH --n N --noise LEVEL --seed S --out CLOUD`
#include "app/commands.h"
#include "core/errors.h"
#include "core/io.h"
#include "gt/sampling.h"

#include <iostream>
#include <memory>

namespace rfeps::app {

Command add_sample_command(CLI::App& app) {
  struct Opts {
    std::string mesh, out;
    std::size_t n = 50000;
    double noise = 0.0;
    std::uint64_t seed = 1;
    bool no_normals = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "sample", "Sample a mesh uniformly by area (exact face normals) and add Gaussian noise");
  sub->add_option("--mesh", o->mesh, "Input mesh (.ply/.off/.obj/.stl)")->required();
  sub->add_option("--n", o->n, "Number of samples")->capture_default_str()->check(CLI::Range(std::size_t(1), std::size_t(1) << 32));
  sub->add_option("--noise", o->noise,
                  "Gaussian noise sigma as a fraction of the bounding-box diagonal (0.005 = 0.5%)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  sub->add_option("--seed", o->seed, "Random seed")->capture_default_str();
  sub->add_flag("--no-normals", o->no_normals, "Do not write normals");
  sub->add_option("--out", o->out, "Output cloud (.ply/.xyz/.xyzn)")->required();
  return {sub, [o] {
            const TriangleMesh mesh = read_mesh(o->mesh);
            gt::SurfaceSamples s = gt::sample_surface(mesh, o->n, o->seed);
            const double sigma = gt::noise_sigma(o->noise, mesh.V);
            if (sigma > 0) gt::add_gaussian_noise(s.P, sigma, o->seed ^ 0x6e6f697365ULL);
            PointCloud cloud;
            cloud.P = std::move(s.P);
            if (!o->no_normals) cloud.N = std::move(s.N);
            write_point_cloud(o->out, cloud);
            std::cout << o->n << " samples of " << o->mesh << " (noise sigma " << sigma << ") -> "
                      << o->out << '\n';
          }};
}

}  // namespace rfeps::app
