#pragma once
// Where `vbic run` writes while the mission runs, and how the result takes the place of an
// earlier run in --out: a failed run never replaces an earlier run's outputs (issue 14).
#include <filesystem>
#include <string>

namespace vbic::app {

/// The mission writes into staging(), a fresh folder beside `out` (same filesystem, so the
/// moves below are renames). Then:
/// - succeeded(): staging becomes `out`; an earlier run there is swapped out in one rename
///   (RENAME_EXCHANGE; where the filesystem lacks it: out → backup, staging → out, remove
///   backup), so a crash never leaves a half-replaced folder;
/// - failed(): an earlier run in `out` is left untouched and the failed run's outputs go to
///   `<out>.failed` (replacing an older one); with nothing in `out` to protect they go to `out`.
/// A crash or Ctrl-C midway leaves `out` as it was and the partial outputs in staging().
class RunOutput {
 public:
  /// Checks `out` (a new folder, an empty one, or an earlier run's: every entry a name a run
  /// writes, since success replaces the whole folder) and creates the staging folder. Throws
  /// std::runtime_error naming --out and what is wrong, std::filesystem_error when the system
  /// refuses to make the folders (read-only, full).
  explicit RunOutput(const std::filesystem::path& out);

  [[nodiscard]] const std::filesystem::path& staging() const { return staging_; }
  [[nodiscard]] const std::filesystem::path& out() const { return out_; }

  /// The run succeeded: its outputs are now in out(). Throws std::filesystem_error if a
  /// rename fails (out() then still holds the earlier run, staging() the new one).
  void succeeded();

  /// The run failed or stopped with an exception: returns where its outputs are now (empty if
  /// it wrote nothing) and says on stderr what was kept where. Never throws.
  std::filesystem::path failed(const std::string& why) noexcept;

 private:
  std::filesystem::path out_;
  std::filesystem::path staging_;
};

}  // namespace vbic::app
