#pragma once
#include <stdexcept>
#include <string>

namespace mineloop {

/// Bad input from the user: malformed or out-of-range configuration, impossible geometry,
/// corrupt files. The CLI turns it into a message and exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace mineloop
