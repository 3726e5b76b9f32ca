#include "core/subprocess.h"

#include "core/errors.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace rfeps {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Waits for `pid` until `deadline_s` seconds after t0 (<= 0: forever). Returns true when it ended
// (status in *status), false at the deadline.
bool wait_until(pid_t pid, int* status, Clock::time_point t0, double deadline_s) {
  auto sleep = std::chrono::milliseconds(1);
  while (true) {
    const pid_t r = ::waitpid(pid, status, deadline_s > 0 ? WNOHANG : 0);
    if (r == pid) return true;
    if (r < 0 && errno != EINTR) throw IoError(std::string("waitpid: ") + std::strerror(errno));
    if (deadline_s > 0 && since(t0) >= deadline_s) return false;
    std::this_thread::sleep_for(sleep);
    if (sleep < std::chrono::milliseconds(50)) sleep *= 2;
  }
}

}  // namespace

std::string SubprocessResult::describe(double timeout_s) const {
  if (timed_out) {
    std::ostringstream s;
    s << "timed out after " << timeout_s << " s";
    return s.str();
  }
  if (signal != 0) return "killed by signal " + std::to_string(signal) + " (" + ::strsignal(signal) + ")";
  return "exit status " + std::to_string(exit_code);
}

SubprocessResult run_subprocess(const std::vector<std::string>& argv, const SubprocessOptions& o) {
  if (argv.empty() || argv[0].empty()) throw InvalidInputError("run_subprocess: empty command");
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);

  posix_spawn_file_actions_t fa;
  posix_spawnattr_t attr;
  posix_spawn_file_actions_init(&fa);
  posix_spawnattr_init(&attr);
  const auto cleanup = [&] {
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
  };
  // Output files are opened here (not in the child) so that an unwritable path is our error,
  // reported with its name.
  const auto open_out = [&](const std::string& path, int target) {
    if (path.empty()) {
      posix_spawn_file_actions_addopen(&fa, target, "/dev/null", O_WRONLY, 0);
      return;
    }
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
      cleanup();
      throw IoError(path + ": cannot open for the output of '" + argv[0] + "': " + std::strerror(errno));
    }
    ::close(fd);
    posix_spawn_file_actions_addopen(&fa, target, path.c_str(), O_WRONLY | O_APPEND, 0);
  };
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  open_out(o.stdout_file, 1);
  open_out(o.stderr_file, 2);
  if (!o.cwd.empty()) {
    if (!std::filesystem::is_directory(o.cwd)) {
      cleanup();
      throw IoError(o.cwd + ": working directory of '" + argv[0] + "' does not exist");
    }
    posix_spawn_file_actions_addchdir_np(&fa, o.cwd.c_str());
  }
  // A process group of its own, so the timeout also stops what the program started (xvfb-run's X
  // server, a Python script's children).
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  posix_spawnattr_setpgroup(&attr, 0);
  sigset_t none, all;
  sigemptyset(&none);
  sigfillset(&all);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &all);

  // The environment: ours, with o.env set or replaced.
  std::vector<std::string> env_strings;
  for (char** e = environ; e && *e; ++e) {
    const std::string entry = *e;
    const std::string key = entry.substr(0, entry.find('='));
    const bool replaced = std::any_of(o.env.begin(), o.env.end(), [&](const auto& kv) { return kv.first == key; });
    if (!replaced) env_strings.push_back(entry);
  }
  for (const auto& [k, v] : o.env) env_strings.push_back(k + "=" + v);
  std::vector<char*> envp;
  for (std::string& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);

  const Clock::time_point t0 = Clock::now();
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, args[0], &fa, &attr, args.data(), envp.data());
  cleanup();
  if (rc != 0) throw IoError("cannot run '" + argv[0] + "': " + std::strerror(rc));

  SubprocessResult r;
  int status = 0;
  if (!wait_until(pid, &status, t0, o.timeout_s)) {
    r.timed_out = true;
    ::kill(-pid, SIGTERM);
    if (!wait_until(pid, &status, Clock::now(), 2.0)) {
      ::kill(-pid, SIGKILL);
      wait_until(pid, &status, t0, 0);
    }
  }
  // Whatever the program left running in its group goes with it.
  ::kill(-pid, SIGKILL);
  r.seconds = since(t0);
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  return r;
}

std::string file_tail(const std::string& path, std::size_t max_bytes) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return "";
  f.seekg(0, std::ios::end);
  const std::streamoff size = f.tellg();
  const std::streamoff start = size > static_cast<std::streamoff>(max_bytes) ? size - static_cast<std::streamoff>(max_bytes) : 0;
  f.seekg(start);
  std::string s(static_cast<std::size_t>(size - start), '\0');
  f.read(s.data(), static_cast<std::streamsize>(s.size()));
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return start > 0 ? "..." + s : s;
}

std::string shell_quote(const std::string& word) {
  const bool plain = !word.empty() && word.find_first_not_of(
                                          "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=+:,@") ==
                                          std::string::npos;
  if (plain) return word;
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string join_command(const std::vector<std::string>& argv) {
  std::string out;
  for (const std::string& a : argv) out += (out.empty() ? "" : " ") + shell_quote(a);
  return out;
}

std::string capture_subprocess(const std::vector<std::string>& argv, double timeout_s) {
  char tmpl[] = "/tmp/rfeps-capture-XXXXXX";
  const int fd = ::mkstemp(tmpl);
  if (fd < 0) throw IoError(std::string("mkstemp: ") + std::strerror(errno));
  ::close(fd);
  const std::string out = tmpl;
  const std::string err = out + ".err";
  SubprocessOptions o;
  o.stdout_file = out;
  o.stderr_file = err;
  o.timeout_s = timeout_s;
  SubprocessResult r;
  try {
    r = run_subprocess(argv, o);
  } catch (...) {
    std::remove(out.c_str());
    std::remove(err.c_str());
    throw;
  }
  std::ifstream f(out, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const std::string err_tail = file_tail(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  if (!r.ok())
    throw std::runtime_error("'" + join_command(argv) + "': " + r.describe(timeout_s) +
                             (err_tail.empty() ? "" : ": " + err_tail));
  return text;
}

}  // namespace rfeps
