#pragma once
// The one exception type for problems a user can fix (bad file, bad option, empty
// region...). Its message says what is wrong and what to do. Programmer errors are
// asserts, not exceptions.

#include <stdexcept>
#include <string>

namespace skelnav {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

/// The work was cancelled through RunContext::progress.
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

/// Process exit statuses of every skelnav program.
enum ExitStatus : int { kExitOk = 0, kExitInternal = 1, kExitBadInput = 2, kExitCancelled = 130 };

}  // namespace skelnav
