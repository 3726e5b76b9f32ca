#pragma once
/// \file subprocess.h
/// Running an external program without a shell: argv as given (the program looked up in PATH),
/// stdin from /dev/null, stdout and stderr into files, a wall-clock timeout that kills the
/// program's whole process group. Used by the `external` methods (baselines/external.h) and by
/// `rfeps slurm --submit` (sbatch). posix_spawnp, so it is safe in a multi-threaded process.

#include <string>
#include <utility>
#include <vector>

namespace rfeps {

struct SubprocessOptions {
  std::string stdout_file;  ///< where stdout goes ("" = /dev/null); truncated
  std::string stderr_file;  ///< where stderr goes ("" = /dev/null); truncated
  double timeout_s = 0;     ///< > 0: SIGTERM to the process group after this many seconds, SIGKILL 2 s later
  std::string cwd;          ///< working directory of the program ("" = inherited)
  /// Variables set (or replaced) in the program's environment, which is otherwise ours.
  std::vector<std::pair<std::string, std::string>> env;
};

struct SubprocessResult {
  int exit_code = -1;      ///< the exit status when it exited normally, else -1
  int signal = 0;          ///< the signal that ended it (0 when it exited)
  bool timed_out = false;  ///< killed by the timeout
  double seconds = 0;      ///< wall time
  /// True when it exited with status 0 within the timeout.
  bool ok() const { return exit_code == 0 && signal == 0 && !timed_out; }
  /// "exit status 3", "killed by signal 9 (Killed)", "timed out after 600 s", "exit status 0".
  std::string describe(double timeout_s) const;
};

/// Runs `argv` (argv[0] is the program) and waits for it. Throws InvalidInputError for an empty
/// argv and IoError when the program cannot be started (not found, not executable; the message
/// names it) or an output file cannot be opened; a program that runs and fails is not an error
/// here: see the result.
SubprocessResult run_subprocess(const std::vector<std::string>& argv, const SubprocessOptions& options = {});

/// Runs `argv` and returns its stdout. Throws like run_subprocess, and std::runtime_error naming
/// the command (with the end of its stderr) when it does not exit with status 0 in time.
std::string capture_subprocess(const std::vector<std::string>& argv, double timeout_s = 60);

/// The last `max_bytes` bytes of a text file ("" when it does not exist), for error messages.
std::string file_tail(const std::string& path, std::size_t max_bytes = 600);

/// Single-quotes `word` for a POSIX shell unless it is made of [A-Za-z0-9_-./=+:,@] only.
std::string shell_quote(const std::string& word);
/// Joins argv for display (and for a shell): each word through shell_quote.
std::string join_command(const std::vector<std::string>& argv);

}  // namespace rfeps
