#pragma once
// One exception type for every user-facing failure: the message names the file,
// the line or frame, and what was expected. Commands catch it, print it and exit non-zero.
#include <stdexcept>
#include <string>

namespace hdtrack {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "file:line: what" — the conventional compiler-style location prefix.
inline Error ErrorAt(const std::string& file, long line, const std::string& what) {
  return Error(file + ":" + std::to_string(line) + ": " + what);
}

}  // namespace hdtrack
