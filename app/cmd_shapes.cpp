// `rfeps shapes --name NAME --out MESH [--features CURVES]` and `rfeps shapes --list`.
#include "app/commands.h"
#include "core/errors.h"
#include "core/io.h"
#include "gt/shapes.h"

#include <iostream>
#include <memory>

namespace rfeps::app {

Command add_shapes_command(CLI::App& app) {
  struct Opts {
    std::string name, out, features;
    bool list = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("shapes", "Write a built-in ground-truth CAD model");
  sub->add_flag("--list", o->list, "List the built-in model names");
  sub->add_option("--name", o->name, "Model name (see --list)");
  sub->add_option("--out", o->out, "Output mesh (.ply/.off/.obj/.stl)");
  sub->add_option("--features", o->features, "Also write its exact feature curves (polyline .obj)");
  return {sub, [o] {
            if (o->list) {
              for (const auto& n : gt::shape_names()) std::cout << n << '\n';
              return;
            }
            if (o->name.empty()) throw InvalidInputError("shapes: --name is required (or --list)");
            if (o->out.empty()) throw InvalidInputError("shapes: --out is required");
            const gt::ShapeModel m = gt::make_shape(o->name);
            write_mesh(o->out, m.mesh);
            if (!o->features.empty()) write_feature_curves(o->features, m.features);
            std::cout << o->name << ": " << m.mesh.V.rows() << " vertices, " << m.mesh.F.rows()
                      << " faces, " << m.features.size() << " feature curves -> " << o->out << '\n';
          }};
}

}  // namespace rfeps::app
