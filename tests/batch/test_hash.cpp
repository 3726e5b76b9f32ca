#include "batch/hash.h"
#include "batch/json_check.h"
#include "core/errors.h"
#include "test_util.h"

#include <gtest/gtest.h>

namespace rfeps::batch {
namespace {

// Reference vectors of the FNV-1a 64 test suite (Fowler/Noll/Vo).
TEST(Fnv1a64, KnownVectors) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
  EXPECT_EQ(to_hex(0x85944171f73967e8ULL), "85944171f73967e8");
  EXPECT_EQ(to_hex(0x1ULL), "0000000000000001");
}

TEST(Fnv1a64, IncrementalEqualsOneShot) {
  EXPECT_EQ(fnv1a64_update(fnv1a64_update(kFnv1a64Basis, "foo"), "bar"), fnv1a64("foobar"));
}

TEST(Fnv1a64, FileMatchesBytesAcrossChunks) {
  test::TempDir dir;
  std::string big(3u << 20, '\0');  // 3 MiB: several 1 MiB read chunks
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>((i * 131u) & 0xff);
  test::write_file(dir / "f.bin", big);
  EXPECT_EQ(fnv1a64_file(dir / "f.bin"), fnv1a64(big));
  test::write_file(dir / "e.bin", "");
  EXPECT_EQ(fnv1a64_file(dir / "e.bin"), kFnv1a64Basis);
  EXPECT_THROW(fnv1a64_file(dir / "missing.bin"), IoError);
}

TEST(FormatNumber, ShortestRoundTrip) {
  EXPECT_EQ(format_number(0), "0");
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(1), "1");
  EXPECT_EQ(format_number(1.5), "1.5");
  EXPECT_EQ(format_number(0.0025), "0.0025");
  EXPECT_EQ(format_number(0.001), "0.001");
  EXPECT_EQ(format_number(50000), "50000");
  EXPECT_EQ(format_number(1.0 / 3.0), "0.3333333333333333");
}

}  // namespace
}  // namespace rfeps::batch
