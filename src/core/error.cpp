#include "adf/core/error.h"

#include <cstdio>
#include <cstdlib>

namespace adf {

void throw_input_error(const std::string& file, const std::string& field, const std::string& what) {
  std::string msg = file;
  if (!field.empty()) msg += ": " + field;
  msg += ": " + what;
  throw InputError(msg);
}

void check_failed(const char* expr, const char* file, int line, const std::string& msg) {
  std::fprintf(stderr, "adf: internal error at %s:%d: %s (%s)\n", file, line, msg.c_str(), expr);
  std::abort();
}

}  // namespace adf
