// Errors carry the exit status the executables return (DESIGN.md, command-line contract), so a library
// can say "bad input" or "interrupted" without knowing about main().
#pragma once
#include <stdexcept>
#include <string>

namespace dcuprl {

enum class ExitStatus : int { ok = 0, failed = 1, bad_input = 2, interrupted = 130 };

class Error : public std::runtime_error {
 public:
  Error(ExitStatus status, const std::string& message) : std::runtime_error(message), status_(status) {}
  ExitStatus status() const { return status_; }

 private:
  ExitStatus status_;
};

// Bad usage or bad input: the message names the file and the field.
class InputError : public Error {
 public:
  explicit InputError(const std::string& message) : Error(ExitStatus::bad_input, message) {}
};

// A failure while running (I/O, numerical trouble).
class RunError : public Error {
 public:
  explicit RunError(const std::string& message) : Error(ExitStatus::failed, message) {}
};

// SIGINT/SIGTERM arrived; the work done so far is kept and `--resume` continues it.
class Interrupted : public Error {
 public:
  explicit Interrupted(const std::string& message) : Error(ExitStatus::interrupted, message) {}
};

}  // namespace dcuprl
