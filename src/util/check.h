// Invariant checks in the style of COLMAP's THROW_CHECK: EOGS_CHECK(cond) << "detail" throws
// InternalError("[file.cc:123] Check failed: cond detail"). Only for invariants, never for user
// input (user input gets a ConfigError/InputError naming the field and the file).
#pragma once

#include "util/error.h"

#include <sstream>
#include <string>

namespace eogs::internal {

// Collects the streamed message and throws from its destructor at the end of the full
// expression.
class CheckFailure {
 public:
  CheckFailure(const char* file, int line, const char* expression) {
    std::string path(file);
    const auto slash = path.find_last_of('/');
    stream_ << "[" << (slash == std::string::npos ? path : path.substr(slash + 1)) << ":" << line
            << "] Check failed: " << expression;
  }
  CheckFailure(const CheckFailure&) = delete;
  CheckFailure& operator=(const CheckFailure&) = delete;
  [[noreturn]] ~CheckFailure() noexcept(false) { throw InternalError(stream_.str()); }

  template <typename T>
  CheckFailure& operator<<(const T& value) {
    stream_ << value;
    return *this;
  }

 private:
  std::ostringstream stream_;
};

}  // namespace eogs::internal

#define EOGS_CHECK(cond) \
  if (cond) {            \
  } else                 \
    ::eogs::internal::CheckFailure(__FILE__, __LINE__, #cond) << " "

#define EOGS_CHECK_OP(a, op, b)                                           \
  if ((a)op(b)) {                                                         \
  } else                                                                  \
    ::eogs::internal::CheckFailure(__FILE__, __LINE__, #a " " #op " " #b) \
        << " (" << (a) << " vs. " << (b) << ") "

#define EOGS_CHECK_EQ(a, b) EOGS_CHECK_OP(a, ==, b)
#define EOGS_CHECK_NE(a, b) EOGS_CHECK_OP(a, !=, b)
#define EOGS_CHECK_LT(a, b) EOGS_CHECK_OP(a, <, b)
#define EOGS_CHECK_LE(a, b) EOGS_CHECK_OP(a, <=, b)
#define EOGS_CHECK_GT(a, b) EOGS_CHECK_OP(a, >, b)
#define EOGS_CHECK_GE(a, b) EOGS_CHECK_OP(a, >=, b)
