#pragma once
// Errors that reach the user. Bad input (files, options) throws boresight::Error with a
// message that names the file, where in it, and what is wrong; the CLI and the desktop
// app catch it at their boundary and show it. assert() is only for programmer mistakes.

#include <cstdint>
#include <stdexcept>
#include <string>

namespace boresight {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// "FILE: at byte OFFSET: PROBLEM" — the form every reader uses for a bad file.
std::string FileErrorMessage(const std::string& path, std::uint64_t byte_offset,
                             const std::string& problem);
// "FILE: PROBLEM"
std::string FileErrorMessage(const std::string& path, const std::string& problem);

// Throws Error("<what>: <message>") when !condition. For option Check()s.
void Require(bool condition, const std::string& message);

}  // namespace boresight
