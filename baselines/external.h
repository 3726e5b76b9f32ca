#pragma once
/// \file external.h
/// Any program as a consolidation or reconstruction method of the harness (`"consolidation":
/// "external"` or `"reconstruction": "external"` with `params`, configs/README.md): the harness
/// writes the input cloud into the case folder, runs the command without a shell
/// (core/subprocess.h: argv as given, a timeout that kills the program's process group, stdout and
/// stderr into `external_stdout.txt` / `external_stderr.txt` of the case folder), reads the output
/// and evaluates it like any built-in method. A non-zero exit, a timeout, a missing, unreadable or
/// empty output is an error naming the method, the reason and the end of the program's stderr (in a
/// batch: a failed case with that message, the sweep goes on).
///
/// Parameters (a JSON object; unknown keys are errors):
/// | key | default | meaning |
/// |---|---|---|
/// | `name` | required | the method's name in case ids and reports (letters, digits, `. _ = + -`) |
/// | `command` | required | argv, a non-empty list of strings; placeholders below |
/// | `input_format` | `ply` | the input cloud: `ply` (binary, x y z [nx ny nz]), `xyz`, `xyzn`, `pwn` |
/// | `output_format` | `ply` | reconstruction: a mesh `ply`, `off`, `obj`, `stl`; consolidation: a cloud format |
/// | `timeout_s` | 600 | wall-clock limit in seconds (> 0) |
/// | `needs_normals` | false | write normals with the input (reconstruction: the consolidation's, which are PCA + consistent orientation for methods without normals; consolidation: PCA + consistent orientation of the raw points) |
/// | `version_command` | none | argv whose stdout (trimmed) is recorded as the tool's version |
/// | `description` | none | free text |
/// Placeholders, replaced inside any argument: `{in}` and `{out}` (the input and output files in
/// the case folder; both must appear in `command`), `{config_dir}` (the folder of the experiment
/// file: filter scripts, Python files; the bytes of the files named through it enter the case
/// hash), `{case_dir}` (the case folder, also the working directory), `{threads}` (the OpenMP
/// threads of the case; the program's environment also gets OMP_NUM_THREADS = {threads} and
/// OMP_WAIT_POLICY = PASSIVE unless they are set already). Any other `{...}` is an error, except `${...}` (e.g. dpkg-query's
/// `-f=${Version}`), which the program gets unchanged.

#include "core/types.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace rfeps::baselines {

enum class ExternalRole { Consolidation, Reconstruction };

struct ExternalMethod {
  std::string name;
  std::vector<std::string> command;
  std::string input_format = "ply";
  std::string output_format = "ply";
  double timeout_s = 600;
  bool needs_normals = false;
  std::vector<std::string> version_command;
  std::string config_dir;  ///< replaces {config_dir} (absolute)
};

/// Parses and checks `params` (see the file comment); `path` names them in errors, e.g.
/// "methods[2].params". Throws InvalidInputError naming the key.
ExternalMethod parse_external_method(const nlohmann::json& params, ExternalRole role, const std::string& config_dir,
                                     const std::string& path);
/// The parameters as JSON (the keys of the file comment, defaults filled in, without config_dir).
nlohmann::json to_json(const ExternalMethod& m);

/// The files the command and version command name through {config_dir}, resolved (whether or not
/// they exist), in order of appearance, without duplicates.
std::vector<std::string> config_files(const ExternalMethod& m);

/// What a run recorded (for case.json): name, command (as run), exit status, seconds, the files of
/// stdout and stderr (relative to the case folder), version (or version_error).
struct ExternalRecord {
  nlohmann::json json = nlohmann::json::object();
};

/// Runs the method as a reconstruction: writes `input` (normals only with needs_normals), runs the
/// command in `work_dir` with `threads` for {threads}, reads the output mesh (vertices that no face
/// uses are dropped). Throws std::runtime_error with the reason (see the file comment).
TriangleMesh run_external_reconstruction(const ExternalMethod& m, const PointCloud& input, const std::string& work_dir,
                                         int threads, ExternalRecord& record);
/// Runs the method as a consolidation: writes `input` (positions; normals with needs_normals, which
/// the caller must then have computed), reads the output cloud (its normals, when it has them).
PointCloud run_external_consolidation(const ExternalMethod& m, const PointCloud& input, const std::string& work_dir,
                                      int threads, ExternalRecord& record);

}  // namespace rfeps::baselines
