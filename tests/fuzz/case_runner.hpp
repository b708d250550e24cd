#pragma once
// One fuzz case in a child process: a crash, std::terminate or a hang there is seen and counted
// by the parent instead of ending the whole run.
#include <filesystem>
#include <functional>
#include <string>

namespace vbic::fuzz {

enum class Outcome {
  parsed,     ///< the entry point returned
  rejected,   ///< it threw a std::exception (the message is kept)
  crashed,    ///< a signal (SIGSEGV, SIGABRT from std::terminate or a sanitizer, ...), or a non-std exception
  hung,       ///< still running after the per-case timeout (killed)
  out_of_memory,  ///< std::bad_alloc: a size taken from the file was trusted (the message names no key)
};

[[nodiscard]] const char* to_string(Outcome outcome);

struct CaseResult {
  Outcome outcome = Outcome::parsed;
  std::string detail;  ///< the exception's message, or the signal / exit status
};

/// Runs `body` in a forked child with a wall-clock timeout and (unless built with
/// AddressSanitizer, which reserves terabytes of address space) a 2 GB address-space limit, so
/// that a size trusted from a file fails as std::bad_alloc rather than swapping the machine.
/// The child's stderr goes to `stderr_path` (libraries' chatter stays out of the report); for a
/// crash or a hang its end, e.g. a sanitizer's report, is appended to the detail.
[[nodiscard]] CaseResult run_case(const std::function<void()>& body, int timeout_s,
                                  const std::filesystem::path& stderr_path);

}  // namespace vbic::fuzz
