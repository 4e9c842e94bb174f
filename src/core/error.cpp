#include "adf/core/error.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace adf {

void throw_input_error(const std::string& file, const std::string& field, const std::string& what) {
  std::string msg = file;
  if (!field.empty()) msg += ": " + field;
  msg += ": " + what;
  // One line, whatever a library's message held (OpenImageIO's errors are one line a cause): inner
  // line breaks become "; ", those that end the message or a parenthesis go.
  for (std::size_t at = msg.find('\n'); at != std::string::npos; at = msg.find('\n', at)) {
    const bool last = at + 1 == msg.size() || msg[at + 1] == '\n' || msg[at + 1] == ')';
    msg.replace(at, 1, last ? "" : "; ");
  }
  throw InputError(msg);
}

void throw_system_error(const std::string& path, const std::string& action, int errno_value) {
  throw SystemError(path + ": " + action + ": " + std::strerror(errno_value));
}

void check_failed(const char* expr, const char* file, int line, const std::string& msg) {
  std::fprintf(stderr, "adf: internal error at %s:%d: %s (%s)\n", file, line, msg.c_str(), expr);
  std::abort();
}

}  // namespace adf
