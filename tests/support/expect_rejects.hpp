#pragma once
/// \file
/// Table-driven checks that a public entry point rejects a bad argument with the documented
/// exception (std::invalid_argument unless told otherwise) and a message that names it.

#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace vbic::testing {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kHuge = 1e300;  ///< finite, but squares and sums of it overflow

/// The message of the std::runtime_error (or derived) that `f` throws; "" when it returns.
template <typename F>
std::string runtime_error_of(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

/// One bad call: a label for the failure message, the call, and a piece of text the exception's
/// message must contain (empty: any message).
struct RejectCase {
  std::string label;
  std::function<void()> call;
  std::string needle;
};

/// Expects `call` to throw exactly an `Exception` (or a type derived from it) whose what()
/// contains `needle`; returning normally or throwing another type fails the test.
template <typename Exception = std::invalid_argument>
void expect_rejected(const RejectCase& c) {
  try {
    c.call();
    ADD_FAILURE() << c.label << ": returned normally, expected an exception";
  } catch (const Exception& e) {
    if (!c.needle.empty()) {
      EXPECT_NE(std::string(e.what()).find(c.needle), std::string::npos)
          << c.label << ": the message does not name '" << c.needle << "': " << e.what();
    }
  } catch (const std::exception& e) {
    ADD_FAILURE() << c.label << ": threw another exception type: " << e.what();
  } catch (...) {
    ADD_FAILURE() << c.label << ": threw something that is not a std::exception";
  }
}

template <typename Exception = std::invalid_argument>
void expect_all_rejected(const std::vector<RejectCase>& cases) {
  for (const RejectCase& c : cases) expect_rejected<Exception>(c);
}

}  // namespace vbic::testing
