#include "baselines/external.h"

#include "core/errors.h"
#include "core/io.h"
#include "core/subprocess.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <set>

namespace rfeps::baselines {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::vector<std::string> kCloudFormats = {"ply", "xyz", "xyzn", "pwn"};
const std::vector<std::string> kMeshFormats = {"ply", "off", "obj", "stl"};
const std::vector<std::string> kPlaceholders = {"{in}", "{out}", "{config_dir}", "{case_dir}", "{threads}"};

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw InvalidInputError(path + ": " + what); }

std::vector<std::string> string_list(const json& v, const std::string& path) {
  if (!v.is_array() || v.empty()) fail(path, "must be a non-empty list of strings, got " + v.dump());
  std::vector<std::string> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_string()) fail(path + "[" + std::to_string(i) + "]", "must be a string, got " + v[i].dump());
    out.push_back(v[i].get<std::string>());
  }
  if (out[0].empty()) fail(path + "[0]", "the program must not be empty");
  return out;
}

// Every {...} in `arg` must be a known placeholder; "${...}" (a dpkg-query format, a shell-style
// variable) is the program's own and passes unchanged.
void check_placeholders(const std::string& arg, const std::string& path) {
  static const std::regex brace(R"(\{[^{}]*\})");
  for (auto it = std::sregex_iterator(arg.begin(), arg.end(), brace); it != std::sregex_iterator(); ++it) {
    if (it->position() > 0 && arg[static_cast<std::size_t>(it->position()) - 1] == '$') continue;
    const std::string p = it->str();
    if (std::find(kPlaceholders.begin(), kPlaceholders.end(), p) == kPlaceholders.end())
      fail(path, "unknown placeholder " + p + " (known: {in} {out} {config_dir} {case_dir} {threads})");
  }
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t pos = 0; (pos = s.find(from, pos)) != std::string::npos; pos += to.size()) s.replace(pos, from.size(), to);
  return s;
}

struct Substitution {
  std::string in, out, config_dir, case_dir, threads;
  std::string apply(std::string a) const {
    a = replace_all(a, "{in}", in);
    a = replace_all(a, "{out}", out);
    a = replace_all(a, "{config_dir}", config_dir);
    a = replace_all(a, "{case_dir}", case_dir);
    return replace_all(a, "{threads}", threads);
  }
  std::vector<std::string> apply(const std::vector<std::string>& argv) const {
    std::vector<std::string> r;
    for (const std::string& a : argv) r.push_back(apply(a));
    return r;
  }
};

bool contains(const std::vector<std::string>& argv, const std::string& what) {
  return std::any_of(argv.begin(), argv.end(), [&](const std::string& a) { return a.find(what) != std::string::npos; });
}

std::string trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  std::size_t b = 0;
  while (b < s.size() && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  return s.substr(b);
}

// Runs the command; returns the output path. Throws with the reason.
std::string run(const ExternalMethod& m, const std::string& work_dir, const std::string& input_file, int threads,
                ExternalRecord& record) {
  const fs::path dir = fs::absolute(work_dir);
  const std::string out_file = (dir / ("external_output." + m.output_format)).string();
  std::error_code ec;
  fs::remove(out_file, ec);  // a stale output must never pass for this run's
  const Substitution sub{input_file, out_file, m.config_dir, dir.string(), std::to_string(std::max(1, threads))};
  const std::vector<std::string> argv = sub.apply(m.command);
  record.json["name"] = m.name;
  record.json["command"] = join_command(argv);
  record.json["stdout"] = "external_stdout.txt";
  record.json["stderr"] = "external_stderr.txt";
  if (!m.version_command.empty()) {
    try {
      record.json["version"] = trim(capture_subprocess(sub.apply(m.version_command), 60));
    } catch (const std::exception& e) {
      record.json["version_error"] = e.what();
    }
  }
  SubprocessOptions o;
  o.stdout_file = (dir / "external_stdout.txt").string();
  o.stderr_file = (dir / "external_stderr.txt").string();
  o.timeout_s = m.timeout_s;
  o.cwd = dir.string();
  // The case's share of the cores: OpenMP programs get its threads, and wait passively (spinning
  // OpenMP threads of two programs on the same cores slowed MeshLab's screened Poisson 3x when two
  // cases ran at once; a user's own setting of the variables wins).
  o.env.push_back({"OMP_NUM_THREADS", std::getenv("OMP_NUM_THREADS") ? std::getenv("OMP_NUM_THREADS") : sub.threads});
  o.env.push_back({"OMP_WAIT_POLICY", std::getenv("OMP_WAIT_POLICY") ? std::getenv("OMP_WAIT_POLICY") : "PASSIVE"});
  const std::string who = "external method '" + m.name + "'";
  SubprocessResult r;
  try {
    r = run_subprocess(argv, o);
  } catch (const std::exception& e) {
    throw std::runtime_error(who + ": " + e.what());
  }
  record.json["exit_code"] = r.exit_code;
  record.json["seconds"] = r.seconds;
  const auto tail = [&] {
    std::string t = file_tail(o.stderr_file, 400);
    if (t.empty()) t = file_tail(o.stdout_file, 400);
    return t.empty() ? std::string() : " (end of its output: " + t + ")";
  };
  if (!r.ok()) throw std::runtime_error(who + ": '" + join_command(argv) + "': " + r.describe(m.timeout_s) + tail());
  if (!fs::exists(out_file, ec) || fs::file_size(out_file, ec) == 0)
    throw std::runtime_error(who + ": the command exited with status 0 but wrote no output '" + out_file + "'" + tail());
  return out_file;
}

void write_input(const ExternalMethod& m, const PointCloud& input, const std::string& path) {
  PointCloud c;
  c.P = input.P;
  if (m.needs_normals) {
    if (!input.has_normals()) throw std::runtime_error("external method '" + m.name + "': needs normals, the input has none");
    c.N = input.N;
  }
  write_point_cloud(path, c);
}

}  // namespace

ExternalMethod parse_external_method(const json& params, ExternalRole role, const std::string& config_dir,
                                     const std::string& path) {
  if (!params.is_object()) fail(path, "must be an object with at least \"name\" and \"command\", got " + params.dump());
  static const std::set<std::string> known = {"name", "command", "input_format", "output_format", "timeout_s",
                                              "needs_normals", "version_command", "description"};
  for (const auto& [k, v] : params.items())
    if (!known.count(k))
      fail(path + "." + k, "unknown key (known: name, command, input_format, output_format, timeout_s, needs_normals, "
                           "version_command, description)");
  ExternalMethod m;
  m.config_dir = config_dir;
  if (!params.contains("name") || !params["name"].is_string()) fail(path + ".name", "required: a string");
  m.name = params["name"].get<std::string>();
  static const std::regex folder(R"([A-Za-z0-9_=+-][A-Za-z0-9._=+-]*)");
  if (!std::regex_match(m.name, folder))
    fail(path + ".name", "'" + m.name + "': letters, digits and . _ = + - only, not starting with '.'");
  if (!params.contains("command")) fail(path + ".command", "required: the program and its arguments");
  m.command = string_list(params["command"], path + ".command");
  for (std::size_t i = 0; i < m.command.size(); ++i) check_placeholders(m.command[i], path + ".command[" + std::to_string(i) + "]");
  if (!contains(m.command, "{in}") || !contains(m.command, "{out}"))
    fail(path + ".command", "must name the input and the output file with {in} and {out}");
  const auto format = [&](const char* key, const std::vector<std::string>& allowed, std::string& dst) {
    if (!params.contains(key)) return;
    if (!params[key].is_string()) fail(path + "." + key, "must be a string");
    dst = params[key].get<std::string>();
    if (std::find(allowed.begin(), allowed.end(), dst) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(path + "." + key, "'" + dst + "' is not one of " + list);
    }
  };
  format("input_format", kCloudFormats, m.input_format);
  format("output_format", role == ExternalRole::Reconstruction ? kMeshFormats : kCloudFormats, m.output_format);
  if (params.contains("timeout_s")) {
    const json& t = params["timeout_s"];
    if (!t.is_number() || !(t.get<double>() > 0)) fail(path + ".timeout_s", "must be a number > 0, got " + t.dump());
    m.timeout_s = t.get<double>();
  }
  if (params.contains("needs_normals")) {
    if (!params["needs_normals"].is_boolean()) fail(path + ".needs_normals", "must be true or false");
    m.needs_normals = params["needs_normals"].get<bool>();
  }
  if (m.needs_normals && (m.input_format == "xyz"))
    fail(path + ".input_format", "'xyz' carries no normals, but needs_normals is true (use ply, xyzn or pwn)");
  if (params.contains("version_command")) {
    m.version_command = string_list(params["version_command"], path + ".version_command");
    for (std::size_t i = 0; i < m.version_command.size(); ++i)
      check_placeholders(m.version_command[i], path + ".version_command[" + std::to_string(i) + "]");
  }
  if (params.contains("description") && !params["description"].is_string()) fail(path + ".description", "must be a string");
  return m;
}

json to_json(const ExternalMethod& m) {
  json j = {{"name", m.name},           {"command", m.command},     {"input_format", m.input_format},
            {"output_format", m.output_format}, {"timeout_s", m.timeout_s}, {"needs_normals", m.needs_normals}};
  if (!m.version_command.empty()) j["version_command"] = m.version_command;
  return j;
}

std::vector<std::string> config_files(const ExternalMethod& m) {
  std::vector<std::string> out;
  std::vector<std::string> all = m.command;
  all.insert(all.end(), m.version_command.begin(), m.version_command.end());
  for (const std::string& a : all) {
    const std::size_t pos = a.find("{config_dir}");
    if (pos == std::string::npos) continue;
    // The file is the part of the argument from {config_dir} on (e.g. "--script={config_dir}/x.mlx").
    const std::string p = (fs::path(m.config_dir) / fs::path(a.substr(pos + 12)).relative_path()).lexically_normal().string();
    if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);
  }
  return out;
}

TriangleMesh run_external_reconstruction(const ExternalMethod& m, const PointCloud& input, const std::string& work_dir,
                                         int threads, ExternalRecord& record) {
  const std::string in_file = (fs::absolute(work_dir) / ("external_input." + m.input_format)).string();
  write_input(m, input, in_file);
  const std::string out_file = run(m, work_dir, in_file, threads, record);
  TriangleMesh mesh;
  try {
    mesh = read_mesh(out_file);
  } catch (const std::exception& e) {
    throw std::runtime_error("external method '" + m.name + "': its output is not a readable mesh: " + e.what());
  }
  // Drop the vertices no face uses (some tools keep every input point), so that the mesh's
  // topology figures describe its surface.
  std::vector<int> index(static_cast<std::size_t>(mesh.V.rows()), -1);
  int used = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      int& i = index[static_cast<std::size_t>(mesh.F(f, k))];
      if (i < 0) i = used++;
      mesh.F(f, k) = i;
    }
  Points V(used, 3);
  for (std::size_t v = 0; v < index.size(); ++v)
    if (index[v] >= 0) V.row(index[v]) = mesh.V.row(static_cast<Eigen::Index>(v));
  mesh.V = std::move(V);
  record.json["output_faces"] = mesh.F.rows();
  std::error_code ec;
  fs::remove(in_file, ec);  // the run's input is consolidated.ply; its output is mesh.ply
  fs::remove(out_file, ec);
  return mesh;
}

PointCloud run_external_consolidation(const ExternalMethod& m, const PointCloud& input, const std::string& work_dir,
                                      int threads, ExternalRecord& record) {
  const std::string in_file = (fs::absolute(work_dir) / ("external_input." + m.input_format)).string();
  write_input(m, input, in_file);
  const std::string out_file = run(m, work_dir, in_file, threads, record);
  PointCloud c;
  try {
    c = read_point_cloud(out_file);
  } catch (const std::exception& e) {
    throw std::runtime_error("external method '" + m.name + "': its output is not a readable point cloud: " + e.what());
  }
  c.labels.clear();
  record.json["output_points"] = c.size();
  std::error_code ec;
  fs::remove(in_file, ec);  // input.ply and consolidated.ply hold both
  fs::remove(out_file, ec);
  return c;
}

}  // namespace rfeps::baselines
