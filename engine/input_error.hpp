#pragma once
// Errors in user input (files, presets): the message names the file, the
// place in it (line and column, or JSON path) and what was expected.
#include <stdexcept>
#include <string>

namespace granbend {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace granbend
