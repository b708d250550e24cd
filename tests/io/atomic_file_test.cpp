#include "vbic/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include "support/expect_rejects.hpp"

#include <cerrno>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <sys/resource.h>
#include <unistd.h>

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

// A write the system refuses (here the file size limit, EFBIG, standing in for a full disk) is
// a std::system_error carrying the errno, so that the CLI tells it from bad input (exit 3).
TEST(AtomicFile, AWriteTheSystemRefusesIsASystemErrorWithItsErrno) {
  const fs::path dir = fs::temp_directory_path() / ("vbic_atomic_efbig_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  rlimit before{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &before), 0);
  const auto old_handler = std::signal(SIGXFSZ, SIG_IGN);  // write() then fails with EFBIG
  rlimit small = before;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  int code = 0;
  try {
    write_file_atomically(dir / "big.csv", [](std::ostream& out) { out << std::string(1 << 20, 'x'); });
  } catch (const std::system_error& e) {
    code = e.code().value();
    EXPECT_NE(std::string(e.what()).find("big.csv"), std::string::npos) << e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &before);
  std::signal(SIGXFSZ, old_handler);
  EXPECT_EQ(code, EFBIG);
  EXPECT_TRUE(fs::is_empty(dir)) << "a partial file was left behind";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vbic::io
