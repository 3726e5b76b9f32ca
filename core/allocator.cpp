#include "core/allocator.h"

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace rfeps {

bool tune_allocator() {
  const char* off = std::getenv("RFEPS_DEFAULT_MALLOC");
  if (off && std::strcmp(off, "0") != 0 && off[0] != '\0') return false;
#if defined(__GLIBC__)
  // Fixed thresholds also switch off glibc's dynamic adjustment of them.
  const bool a = mallopt(M_MMAP_THRESHOLD, 256 << 20) == 1;
  const bool b = mallopt(M_TRIM_THRESHOLD, 512 << 20) == 1;
  return a && b;
#else
  return false;
#endif
}

}  // namespace rfeps
