#pragma once

#include <stdexcept>
#include <string>

namespace mavtrack {

/// Bad input (file, message, configuration). `what()` names the input and the problem.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace mavtrack
