#include "core/errors.h"
#include "core/subprocess.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

namespace rfeps {
namespace {

std::string temp_file(const std::string& stem) {
  return (std::filesystem::temp_directory_path() / (stem + "_" + std::to_string(::getpid()))).string();
}

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

TEST(Subprocess, ExitStatusAndOutputFiles) {
  SubprocessOptions o;
  o.stdout_file = temp_file("sp_out");
  o.stderr_file = temp_file("sp_err");
  const SubprocessResult r = run_subprocess({"sh", "-c", "echo out; echo err >&2; exit 7"}, o);
  EXPECT_EQ(r.exit_code, 7);
  EXPECT_EQ(r.signal, 0);
  EXPECT_FALSE(r.timed_out);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.describe(0), "exit status 7");
  EXPECT_EQ(slurp(o.stdout_file), "out\n");
  EXPECT_EQ(slurp(o.stderr_file), "err\n");
  EXPECT_EQ(file_tail(o.stderr_file), "err");
  EXPECT_TRUE(run_subprocess({"true"}).ok());
  std::filesystem::remove(o.stdout_file);
  std::filesystem::remove(o.stderr_file);
}

TEST(Subprocess, ArgumentsReachTheProgramUnchangedWithoutAShell) {
  // A word with spaces, quotes and $ stays one argument, not expanded.
  const std::string out = capture_subprocess({"printf", "[%s]", "a b", "$HOME", "it's"});
  EXPECT_EQ(out, "[a b][$HOME][it's]");
  EXPECT_EQ(join_command({"printf", "a b", "x"}), "printf 'a b' x");
}

TEST(Subprocess, ShellQuote) {
  EXPECT_EQ(shell_quote("/a/b-c_d.json"), "/a/b-c_d.json");
  EXPECT_EQ(shell_quote("a b"), "'a b'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
  EXPECT_EQ(shell_quote(""), "''");
  EXPECT_EQ(shell_quote("$HOME"), "'$HOME'");
}

TEST(Subprocess, SignalAndTimeoutKillTheWholeGroup) {
  const SubprocessResult killed = run_subprocess({"sh", "-c", "kill -9 $$"});
  EXPECT_EQ(killed.signal, SIGKILL);
  EXPECT_EQ(killed.exit_code, -1);
  // The shell starts a child that would outlive it; the timeout ends both within a few seconds.
  const std::string pidfile = temp_file("sp_child");
  SubprocessOptions o;
  o.timeout_s = 0.5;
  const auto t0 = std::chrono::steady_clock::now();
  const SubprocessResult r = run_subprocess({"sh", "-c", "sleep 60 & echo $! > " + pidfile + "; wait"}, o);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(r.timed_out);
  EXPECT_FALSE(r.ok());
  EXPECT_LT(s, 5.0);
  EXPECT_EQ(r.describe(0.5), "timed out after 0.5 s");
  const pid_t child = static_cast<pid_t>(std::stol(slurp(pidfile)));
  // The background sleep got the group's SIGTERM/SIGKILL (reaped by init: give it a moment).
  bool gone = false;
  for (int i = 0; i < 100 && !gone; ++i) {
    gone = ::kill(child, 0) != 0 || slurp("/proc/" + std::to_string(child) + "/stat").find(" Z ") != std::string::npos;
    if (!gone) ::usleep(20000);
  }
  EXPECT_TRUE(gone) << "child " << child << " survived the timeout";
  std::filesystem::remove(pidfile);
}

TEST(Subprocess, ErrorsNameTheProgramAndTheFile) {
  try {
    run_subprocess({"/nonexistent/tool", "x"});
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot run '/nonexistent/tool': No such file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(run_subprocess({}), InvalidInputError);
  SubprocessOptions o;
  o.stdout_file = "/nonexistent/dir/out.txt";
  try {
    run_subprocess({"true"}, o);
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/out.txt: cannot open"), std::string::npos) << e.what();
  }
  try {
    capture_subprocess({"sh", "-c", "echo bad thing >&2; exit 2"});
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("exit status 2: bad thing"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rfeps
