#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace tactex {

/// Bad input or misuse that a user can act on: a malformed file, an unknown name, a
/// non-finite pose. The message is one line, names the file or field where there is one,
/// and says what was expected. The CLI prints it on stderr and exits non-zero.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

namespace internal {
[[noreturn]] inline void ThrowCheckFailure(const char* condition, const char* file, int line,
                                           const std::string& detail) {
  std::ostringstream out;
  out << "internal error: " << condition << " failed at " << file << ":" << line;
  if (!detail.empty()) out << ": " << detail;
  throw std::logic_error(out.str());
}
}  // namespace internal

}  // namespace tactex

/// Throws tactex::Error with a message built by stream insertion:
/// `TACTEX_THROW("object.yaml: mass_kg must be > 0, got " << mass);`
#define TACTEX_THROW(message_stream)             \
  do {                                           \
    std::ostringstream tactex_throw_stream_;     \
    tactex_throw_stream_ << message_stream;      \
    throw ::tactex::Error(tactex_throw_stream_.str()); \
  } while (false)

/// The one always-on invariant check (docs/architecture.md, "Conventions"): a failure is a bug in
/// tactex, not bad input, and throws std::logic_error naming the condition and the place.
#define TACTEX_CHECK(condition)                                                         \
  do {                                                                                  \
    if (!(condition)) ::tactex::internal::ThrowCheckFailure(#condition, __FILE__, __LINE__, ""); \
  } while (false)
