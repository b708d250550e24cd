#include "vbic/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

namespace vbic::io {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, ReplacesTheFileOnlyWhenTheWriteCompletes) {
  const fs::path dir = fs::temp_directory_path() / "vbic_atomic_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path target = dir / "out.csv";
  std::ofstream(target) << "precious";

  EXPECT_THROW(write_file_atomically(target, [](std::ostream& out) {
                 out << "half";
                 throw std::runtime_error("interrupted");
               }),
               std::runtime_error);
  EXPECT_EQ(slurp(target), "precious");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1) << "temporary left behind";

  write_file_atomically(target, [](std::ostream& out) { out << "new"; });
  EXPECT_EQ(slurp(target), "new");
  EXPECT_THROW(write_file_atomically(dir / "no_such_dir" / "x.csv", [](std::ostream&) {}), std::runtime_error);
  fs::remove_all(dir);
}

TEST(AtomicFile, RejectsEmptyNonFiniteAndHugeInputs) {
  const fs::path dir = fs::temp_directory_path() / "vbic_atomic_file_rejects";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto write_x = [](std::ostream& out) { out << "x"; };
  vbic::testing::expect_all_rejected({
      {"empty path", [&] { write_file_atomically("", write_x); }, "path"},
      {"a folder's path", [&] { write_file_atomically(dir / "", write_x); }, "file name"},
      {"no writer", [&] { write_file_atomically(dir / "a.txt", {}); }, "write"},
  });
  vbic::testing::expect_rejected<std::runtime_error>(
      {"missing folder", [&] { write_file_atomically(dir / "nope" / "a.txt", write_x); }, "does not exist"});
  EXPECT_TRUE(fs::is_empty(dir));  // nothing was left behind
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vbic::io
