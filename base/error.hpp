#pragma once
// One error type for every bad input the engine can meet. The CLI prints what() on one line and
// exits non-zero; library code never prints and never aborts on user input.
#include <stdexcept>
#include <string>

namespace laxray {

struct Error : std::runtime_error {
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace laxray
