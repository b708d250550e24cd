#include "vbic/io/atomic_file.hpp"

#include <fstream>
#include <atomic>
#include <thread>
#include <cerrno>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

namespace vbic::io {
namespace {

// The error the failed stream operation left in errno (EIO if it left none).
std::error_code last_error() { return std::error_code(errno != 0 ? errno : EIO, std::generic_category()); }

}  // namespace

void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write,
                           bool binary) {
  if (path.empty()) throw std::invalid_argument("write_file_atomically: empty path; expected a file's path");
  if (!path.has_filename()) {
    throw std::invalid_argument("write_file_atomically: '" + path.string() + "' has no file name; expected a file's path");
  }
  if (!write) throw std::invalid_argument("write_file_atomically: no write function given for '" + path.string() + "'");
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(dir)) {
    throw std::runtime_error("cannot write '" + path.string() + "': directory '" + dir.string() + "' does not exist");
  }
  // Unique per process and call; the name starts with '.' so partial files stay out of sight.
  static std::atomic<std::uint64_t> counter{0};
  const std::uint64_t salt = counter.fetch_add(1) ^ (std::hash<std::thread::id>{}(std::this_thread::get_id()) << 20);
  std::string name = ".";
  name += path.filename().string();
  name += ".tmp-";
  name += std::to_string(::getpid());
  name += '-';
  name += std::to_string(salt);
  const std::filesystem::path tmp = dir / name;
  try {
    errno = 0;
    std::ofstream out(tmp, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
    if (!out) throw std::system_error(last_error(), "cannot create '" + tmp.string() + "'");
    write(out);
    out.flush();
    if (!out) throw std::system_error(last_error(), "write to '" + tmp.string() + "' failed (disk full?)");
    out.close();
    if (!out) throw std::system_error(last_error(), "write to '" + tmp.string() + "' failed (disk full?)");
    std::filesystem::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

}  // namespace vbic::io
