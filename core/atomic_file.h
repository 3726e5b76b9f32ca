#pragma once
/// \file atomic_file.h
/// Atomic writes: data goes to a temporary file in the destination's folder, which is renamed
/// over the destination only when writing succeeded. A failed or interrupted write leaves no
/// partial output behind.

#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

namespace rfeps {

/// Calls `write(os)` on a temporary file next to `path`, then renames it to `path`.
/// Throws IoError (naming `path`) when the file cannot be created, the writer throws, or the
/// stream is bad afterwards; the temporary is removed in every failure case.
void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& write,
                       bool binary = false);

/// For libraries that write to a file name themselves: calls `write(tmp_path)` with a temporary
/// path next to `path` and renames it on success (the writer returns false or throws on failure).
void write_path_atomic(const std::string& path, const std::function<bool(const std::string&)>& write);

/// Writes a whole string atomically.
void write_text_atomic(const std::string& path, const std::string& text);

/// One output of write_all_or_nothing: its path and a writer that writes it (atomically, e.g.
/// with write_text_atomic or an io.h writer).
struct OutputFile {
  std::string path;
  std::function<void(const std::string& path)> write;
};

/// Writes several outputs of one command in order; when one fails, the ones already written are
/// removed before the error is rethrown, so that a command leaves all its outputs or none (each
/// single write is atomic already).
void write_all_or_nothing(const std::vector<OutputFile>& outputs);

/// Reads a whole file; throws IoError naming the file when it is missing or unreadable.
std::string read_text_file(const std::string& path);

}  // namespace rfeps
