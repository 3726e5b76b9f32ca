#include "core/atomic_file.h"

#include "core/errors.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace rfeps {

namespace fs = std::filesystem;

namespace {

std::string temp_name_for(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  const std::string name = "." + p.filename().string() + ".tmp." + std::to_string(::getpid()) + "." +
                           std::to_string(counter.fetch_add(1));
  return (dir / name).string();
}

void commit(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError(path + ": cannot rename temporary file into place: " + ec.message());
  }
}

}  // namespace

void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& write,
                       bool binary) {
  const std::string tmp = temp_name_for(path);
  {
    std::ofstream os(tmp, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
    if (!os) throw IoError(path + ": cannot create file (" + std::strerror(errno) + ")");
    try {
      write(os);
      os.flush();
    } catch (...) {
      os.close();
      std::error_code ec;
      fs::remove(tmp, ec);
      throw;
    }
    if (!os) {
      os.close();
      std::error_code ec;
      fs::remove(tmp, ec);
      throw IoError(path + ": write failed");
    }
  }
  commit(tmp, path);
}

void write_path_atomic(const std::string& path, const std::function<bool(const std::string&)>& write) {
  const std::string tmp = temp_name_for(path);
  bool ok = false;
  try {
    ok = write(tmp);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  if (!ok) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw IoError(path + ": write failed");
  }
  commit(tmp, path);
}

void write_text_atomic(const std::string& path, const std::string& text) {
  write_file_atomic(path, [&](std::ostream& os) { os << text; }, true);
}

void write_all_or_nothing(const std::vector<OutputFile>& outputs) {
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    try {
      outputs[k].write(outputs[k].path);
    } catch (...) {
      std::error_code ec;
      for (std::size_t j = 0; j < k; ++j) fs::remove(outputs[j].path, ec);
      throw;
    }
  }
}

std::string read_text_file(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path + ": file does not exist");
  if (fs::is_directory(path, ec)) throw IoError(path + ": is a directory, not a file");
  std::ifstream is(path, std::ios::binary);
  if (!is) throw IoError(path + ": cannot open file (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

}  // namespace rfeps
