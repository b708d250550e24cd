#pragma once
/// \file
/// Writing a file so that readers see either the old contents or the complete new ones.

#include <filesystem>
#include <functional>
#include <ostream>

namespace vbic::io {

/// Calls `write` with a stream on a temporary file beside `path`, then renames it over `path`.
/// If `write` throws or the stream fails, the temporary is removed, `path` is untouched, and
/// the original exception propagates, or std::system_error (a std::runtime_error carrying the
/// errno: ENOSPC for a full disk) when the file cannot be created, written or renamed; a missing
/// directory is std::runtime_error. Throws std::invalid_argument, writing
/// nothing, for an empty path, a path without a file name or an empty `write`.
void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write,
                           bool binary = false);

}  // namespace vbic::io
