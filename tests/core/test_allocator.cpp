// The allocator tuning of core/allocator.h: on glibc it takes effect, RFEPS_DEFAULT_MALLOC opts out.
#include "core/allocator.h"

#include <gtest/gtest.h>

#include <cstdlib>

TEST(Allocator, TunesGlibcUnlessOptedOut) {
  ::setenv("RFEPS_DEFAULT_MALLOC", "1", 1);
  EXPECT_FALSE(rfeps::tune_allocator());
  ::setenv("RFEPS_DEFAULT_MALLOC", "0", 1);
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
  EXPECT_TRUE(rfeps::tune_allocator());  // (AddressSanitizer's allocator ignores mallopt)
#else
  EXPECT_FALSE(rfeps::tune_allocator());
#endif
  ::unsetenv("RFEPS_DEFAULT_MALLOC");
}
