#include "vbic/io/atomic_file.hpp"

#include <fstream>
#include <random>
#include <stdexcept>
#include <unistd.h>

namespace vbic::io {

void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write,
                           bool binary) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  if (!std::filesystem::is_directory(dir)) {
    throw std::runtime_error("cannot write '" + path.string() + "': directory '" + dir.string() + "' does not exist");
  }
  // Unique per process and call; the name starts with '.' so partial files stay out of sight.
  static thread_local std::mt19937_64 salt(static_cast<std::uint64_t>(::getpid()) * 1000003u);
  std::string name = ".";
  name += path.filename().string();
  name += ".tmp-";
  name += std::to_string(::getpid());
  name += '-';
  name += std::to_string(salt());
  const std::filesystem::path tmp = dir / name;
  try {
    std::ofstream out(tmp, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
    if (!out) throw std::runtime_error("cannot create '" + tmp.string() + "'");
    write(out);
    out.flush();
    if (!out) throw std::runtime_error("write to '" + tmp.string() + "' failed (disk full?)");
    out.close();
    std::filesystem::rename(tmp, path);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

}  // namespace vbic::io
