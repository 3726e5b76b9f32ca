#pragma once
/// \file log.h
/// One levelled logging facade. Library code logs through it; the sink (stderr by default) and
/// the level are chosen by the application. Progress is reported through callbacks, not logs.

#include <functional>
#include <sstream>
#include <string>

namespace rfeps {

enum class LogLevel { Debug = 0, Info = 1, Warning = 2, Error = 3, Off = 4 };

void set_log_level(LogLevel level);
LogLevel log_level();
/// Replaces the sink (thread-safe calls are serialized by the facade). nullptr restores stderr.
void set_log_sink(std::function<void(LogLevel, const std::string&)> sink);
void log_message(LogLevel level, const std::string& message);

template <class... Args>
void log(LogLevel level, const Args&... args) {
  if (level < log_level()) return;
  std::ostringstream ss;
  (ss << ... << args);
  log_message(level, ss.str());
}
template <class... Args> void log_debug(const Args&... a) { log(LogLevel::Debug, a...); }
template <class... Args> void log_info(const Args&... a) { log(LogLevel::Info, a...); }
template <class... Args> void log_warning(const Args&... a) { log(LogLevel::Warning, a...); }
template <class... Args> void log_error(const Args&... a) { log(LogLevel::Error, a...); }

/// Progress callback: receives a fraction in [0,1]; returning false asks the algorithm to stop
/// (it then throws Cancelled).
using ProgressCallback = std::function<bool(double)>;

}  // namespace rfeps
