// Fork per case with a watchdog (see case_runner.hpp).
#include "case_runner.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <exception>
#include <fstream>
#include <new>
#include <stdexcept>
#include <sstream>
#include <string>
#include <thread>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#if defined(__SANITIZE_ADDRESS__)
#define VBIC_FUZZ_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VBIC_FUZZ_ASAN 1
#endif
#endif

namespace vbic::fuzz {
namespace {

// Child exit codes; anything else (or a signal) is a crash.
constexpr int kParsed = 0;
constexpr int kRejected = 10;
constexpr int kBadAlloc = 11;
constexpr int kNonStd = 12;

// At most 4000 bytes, well inside a pipe's buffer: the child never blocks on its parent.
void write_all(int fd, const std::string& text) {
  const std::size_t size = std::min<std::size_t>(text.size(), 4000);
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, text.data() + done, size - done);
    if (n <= 0 && errno != EINTR) return;
    if (n > 0) done += static_cast<std::size_t>(n);
  }
}

[[noreturn]] void child(const std::function<void()>& body, int fd, const std::filesystem::path& stderr_path) {
  const int err = ::open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (err >= 0) ::dup2(err, 2);
#ifndef VBIC_FUZZ_ASAN
  const rlimit limit{2ull << 30, 2ull << 30};
  ::setrlimit(RLIMIT_AS, &limit);
#endif
  int code = kParsed;
  try {
    body();
  } catch (const std::bad_alloc& e) {
    write_all(fd, e.what());
    code = kBadAlloc;
  } catch (const std::exception& e) {
    write_all(fd, e.what());
    code = kRejected;
  } catch (...) {
    write_all(fd, "an exception not derived from std::exception");
    code = kNonStd;
  }
  ::close(fd);
  std::_Exit(code);  // no atexit handlers or static destructors: the parent owns those
}

}  // namespace

const char* to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::parsed: return "parsed";
    case Outcome::rejected: return "rejected";
    case Outcome::crashed: return "crashed";
    case Outcome::hung: return "hung";
    case Outcome::out_of_memory: return "out_of_memory";
  }
  return "?";
}

CaseResult run_case(const std::function<void()>& body, int timeout_s, const std::filesystem::path& stderr_path) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error(std::string("fuzz: pipe failed: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fuzz: fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    ::close(fds[0]);
    child(body, fds[1], stderr_path);
  }
  ::close(fds[1]);
  // Watchdog: poll the child; past the timeout it is killed and the case counts as a hang.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  int status = 0;
  bool timed_out = false;
  while (true) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) break;
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  // The message (at most 4000 bytes) was written before exit, so it sits in the pipe's buffer.
  std::string message;
  char buffer[4096];
  ssize_t n = 0;
  while ((n = ::read(fds[0], buffer, sizeof buffer)) > 0 && message.size() < 65536) message.append(buffer, static_cast<std::size_t>(n));
  ::close(fds[0]);

  CaseResult result;
  result.detail = message;
  if (timed_out) {
    result.outcome = Outcome::hung;
    result.detail = "no result after " + std::to_string(timeout_s) + " s";
  } else if (WIFSIGNALED(status)) {
    result.outcome = Outcome::crashed;
    result.detail = std::string("signal ") + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  } else if (WIFEXITED(status) && WEXITSTATUS(status) == kParsed) {
    result.outcome = Outcome::parsed;
  } else if (WIFEXITED(status) && WEXITSTATUS(status) == kRejected) {
    result.outcome = Outcome::rejected;
  } else if (WIFEXITED(status) && WEXITSTATUS(status) == kBadAlloc) {
    result.outcome = Outcome::out_of_memory;
  } else {
    result.outcome = Outcome::crashed;
    if (!(WIFEXITED(status) && WEXITSTATUS(status) == kNonStd)) {
      result.detail = "exit status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + " " + message;
    }
  }
  if (result.outcome == Outcome::crashed || result.outcome == Outcome::hung) {
    std::ifstream err(stderr_path, std::ios::binary);
    std::ostringstream text;
    text << err.rdbuf();
    const std::string tail = text.str();
    if (!tail.empty()) result.detail += "\n--- stderr (end) ---\n" + tail.substr(tail.size() > 3000 ? tail.size() - 3000 : 0);
  }
  return result;
}

}  // namespace vbic::fuzz
