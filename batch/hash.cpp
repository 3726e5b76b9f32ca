#include "batch/hash.h"

#include "core/errors.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <vector>

namespace rfeps::batch {

std::uint64_t fnv1a64_update(std::uint64_t h, std::string_view bytes) {
  constexpr std::uint64_t kPrime = 0x100000001b3ULL;
  for (const char c : bytes) {
    h ^= static_cast<std::uint8_t>(c);
    h *= kPrime;
  }
  return h;
}

std::uint64_t fnv1a64(std::string_view bytes) { return fnv1a64_update(kFnv1a64Basis, bytes); }

std::uint64_t fnv1a64_file(const std::string& path) {
  std::ifstream is(path, std::ios::binary);
  if (!is) throw IoError(path + ": cannot open file (" + std::strerror(errno) + ")");
  std::vector<char> buf(1 << 20);
  std::uint64_t h = kFnv1a64Basis;
  while (is) {
    is.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const std::streamsize got = is.gcount();
    if (got > 0) h = fnv1a64_update(h, std::string_view(buf.data(), static_cast<std::size_t>(got)));
  }
  if (is.bad()) throw IoError(path + ": read failed");
  return h;
}

std::string to_hex(std::uint64_t h) {
  static const char* digits = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i) {
    s[static_cast<std::size_t>(i)] = digits[h & 0xf];
    h >>= 4;
  }
  return s;
}

}  // namespace rfeps::batch
