// vbic run's output folder: write beside --out, then move into place (see run_output.hpp).
#include "run_output.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <stdexcept>
#include <system_error>
#include <fcntl.h>
#include <unistd.h>

namespace vbic::app {
namespace fs = std::filesystem;
namespace {

// Every name a mission writes at the top of its folder (docs/scenario.md, "Outputs").
constexpr std::array<const char*, 12> kRunEntries = {"metrics.json", "scenario.resolved.yaml", "log.csv", "projected.csv", "envelope.csv",
                                                   "footpoints.ply", "map.ply", "dense.ply", "trajectory_true.txt",
                                                   "trajectory_estimated.txt", "frames", "figures"};

bool is_run_entry(const std::string& name) {
  for (const char* entry : kRunEntries) {
    if (name == entry) return true;
  }
  // A partial file of an atomic write (io/atomic_file.cpp: ".<name>.tmp-<pid>-<salt>").
  return name.size() > 1 && name[0] == '.' && name.find(".tmp-") != std::string::npos;
}

// The first entry of `dir` that no run writes, or "" if every entry is a run's.
std::string foreign_entry(const fs::path& dir) {
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (!is_run_entry(name)) return name;
  }
  return {};
}

bool empty_or_missing(const fs::path& dir) {
  std::error_code ec;
  return !fs::exists(dir, ec) || (fs::is_directory(dir, ec) && fs::is_empty(dir, ec));
}

fs::path sibling(const fs::path& out, const std::string& suffix) {
  return out.parent_path() / (out.filename().string() + suffix);
}

// Swaps two folders in one step (Linux renameat2); false where the filesystem cannot.
bool exchange(const fs::path& a, const fs::path& b) {
#ifdef RENAME_EXCHANGE
  if (::renameat2(AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), RENAME_EXCHANGE) == 0) return true;
  if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP) {
    throw fs::filesystem_error("cannot swap the new run into place", a, b,
                               std::error_code(errno, std::generic_category()));
  }
#else
  (void)a;
  (void)b;
#endif
  return false;
}

}  // namespace

RunOutput::RunOutput(const fs::path& out) {
  out_ = fs::absolute(out).lexically_normal();
  if (out_.filename().empty()) out_ = out_.parent_path();  // "runs/x/" names runs/x
  const std::string where = "--out '" + out.string() + "'";
  if (fs::exists(out_)) {
    if (!fs::is_directory(out_)) {
      throw std::runtime_error(where + " is a file; expected a folder (a new one, or an earlier run's)");
    }
    const fs::path here = fs::current_path();
    const fs::path canonical = fs::canonical(out_);
    const auto [end, rest] = std::mismatch(canonical.begin(), canonical.end(), here.begin(), here.end());
    if (end == canonical.end()) {
      throw std::runtime_error(where + " is the current folder or holds it; expected a folder of its own");
    }
    (void)rest;
    if (const std::string name = foreign_entry(out_); !name.empty()) {
      throw std::runtime_error(where + " holds '" + name +
                               "', which no run writes; a run that succeeds replaces the whole folder, so "
                               "--out must be a new folder, an empty one, or an earlier run's");
    }
  }
  // A file where a folder must be is bad input (exit 2); a folder that cannot be made (read-only,
  // full, /proc) is the system's refusal, std::filesystem_error (exit 3).
  for (fs::path p = out_.parent_path(); !p.empty(); p = p.parent_path()) {
    std::error_code ec;
    if (fs::exists(p, ec)) {
      if (!fs::is_directory(p, ec)) {
        throw std::runtime_error(where + ": '" + p.string() + "' is a file; expected a folder above the outputs");
      }
      break;
    }
    if (p == p.parent_path()) break;
  }
  if (out_.has_parent_path()) fs::create_directories(out_.parent_path());
  // Beside --out, so that moving it into place is a rename; the pid keeps parallel runs apart.
  const std::string base = ".partial-" + std::to_string(::getpid());
  staging_ = sibling(out_, base);
  for (int k = 2; !fs::create_directory(staging_); ++k) staging_ = sibling(out_, base + "-" + std::to_string(k));
}

void RunOutput::succeeded() {
  if (!fs::exists(out_)) {
    fs::rename(staging_, out_);
    return;
  }
  if (!exchange(staging_, out_)) {
    const fs::path backup = sibling(out_, ".replaced-" + std::to_string(::getpid()));
    fs::rename(out_, backup);
    try {
      fs::rename(staging_, out_);
    } catch (...) {
      fs::rename(backup, out_);
      throw;
    }
    fs::remove_all(backup);
    return;
  }
  fs::remove_all(staging_);  // now the earlier run
}

fs::path RunOutput::failed(const std::string& why) noexcept {
  std::error_code ec;
  if (fs::is_empty(staging_, ec) && !ec) {
    fs::remove(staging_, ec);
    return {};
  }
  if (empty_or_missing(out_)) {  // nothing to protect: the failed run is the only one
    fs::remove(out_, ec);
    fs::rename(staging_, out_, ec);
    if (!ec) return out_;
  } else {
    const fs::path kept = sibling(out_, ".failed");
    // Replace an older failed run, never a folder of something else that happens to be there.
    std::string foreign;
    try {
      if (fs::is_directory(kept)) foreign = foreign_entry(kept);
    } catch (const std::exception&) {
      foreign = "?";
    }
    if (foreign.empty()) {
      fs::remove_all(kept, ec);
      ec.clear();
      fs::rename(staging_, kept, ec);
      if (!ec) {
        std::fprintf(stderr, "vbic run: %s: outputs kept in '%s'; the earlier run in '%s' is left as it was\n",
                     why.c_str(), kept.string().c_str(), out_.string().c_str());
        return kept;
      }
    }
  }
  std::fprintf(stderr, "vbic run: %s: outputs left in '%s'; '%s' is left as it was\n", why.c_str(),
               staging_.string().c_str(), out_.string().c_str());
  return staging_;
}

}  // namespace vbic::app
