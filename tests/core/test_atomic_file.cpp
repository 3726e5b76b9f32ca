#include "core/atomic_file.h"
#include "core/errors.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace rfeps {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("rfeps_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::size_t count_files(const fs::path& d) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(d), fs::directory_iterator()));
}

TEST(AtomicFile, WritesAndReplaces) {
  const fs::path d = fresh_dir("atomic");
  const std::string f = (d / "a.txt").string();
  write_text_atomic(f, "one");
  write_text_atomic(f, "two");
  EXPECT_EQ(read_text_file(f), "two");
  EXPECT_EQ(count_files(d), 1u);
  fs::remove_all(d);
}

TEST(AtomicFile, FailingWriterLeavesNothing) {
  const fs::path d = fresh_dir("atomic_fail");
  const std::string f = (d / "b.txt").string();
  EXPECT_THROW(write_file_atomic(f, [](std::ostream& os) {
                 os << "partial";
                 throw IoError("boom");
               }),
               IoError);
  EXPECT_FALSE(fs::exists(f));
  EXPECT_EQ(count_files(d), 0u);
  EXPECT_THROW(write_path_atomic(f, [](const std::string& tmp) {
                 std::ofstream(tmp) << "partial";
                 return false;
               }),
               IoError);
  EXPECT_EQ(count_files(d), 0u);
  // Existing file is kept intact when a later write fails.
  write_text_atomic(f, "good");
  EXPECT_THROW(write_file_atomic(f, [](std::ostream&) { throw IoError("x"); }), IoError);
  EXPECT_EQ(read_text_file(f), "good");
  fs::remove_all(d);
}

TEST(AtomicFile, AllOrNothingRemovesTheEarlierOutputsOnAFailure) {
  const fs::path d = fresh_dir("atomic_all");
  const std::string a = (d / "a.txt").string(), b = (d / "b.txt").string();
  auto text = [](const char* t) { return [t](const std::string& p) { write_text_atomic(p, t); }; };
  write_all_or_nothing({{a, text("1")}, {b, text("2")}});
  EXPECT_EQ(read_text_file(a), "1");
  EXPECT_EQ(read_text_file(b), "2");
  // The second output's folder does not exist: the first, written already, is removed.
  const std::string c = (d / "c.txt").string(), bad = (d / "missing" / "x.txt").string();
  EXPECT_THROW(write_all_or_nothing({{c, text("3")}, {bad, text("4")}}), IoError);
  EXPECT_FALSE(fs::exists(c));
  // A writer that throws: the same, and the error is the writer's.
  EXPECT_THROW(write_all_or_nothing({{c, text("3")}, {b, [](const std::string&) { throw InvalidInputError("x"); }}}),
               InvalidInputError);
  EXPECT_FALSE(fs::exists(c));
  EXPECT_EQ(read_text_file(b), "2");  // a failed output keeps the earlier file at its own path
  EXPECT_EQ(count_files(d), 2u);
  fs::remove_all(d);
}

TEST(AtomicFile, ErrorsNameTheFile) {
  try {
    read_text_file("/nonexistent/dir/x.txt");
    FAIL();
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.txt"), std::string::npos);
  }
  EXPECT_THROW(write_text_atomic("/nonexistent/dir/x.txt", "a"), IoError);
}

}  // namespace
}  // namespace rfeps
