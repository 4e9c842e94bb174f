#pragma once
// Three tiers of failure (docs/conventions.md):
//  - InputError: the user's input is wrong. The message names the file, the field or frame
//    and what was expected; main() prints it on one line and exits with status 2.
//  - SystemError: the system refused a correct request (disk full, permission, read-only file
//    system). The message names the path, the action and the system's cause; main() prints it
//    on one line and exits with status 1.
//  - ADF_CHECK: a broken internal invariant, a bug. Aborts with the location.
#include <stdexcept>
#include <string>

namespace adf {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SystemError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "<file>: <field>: <what>", e.g. "transforms.json: frames[12].transform_matrix: expected 4x4, got 3 rows".
[[noreturn]] void throw_input_error(const std::string& file, const std::string& field,
                                    const std::string& what);

// "<path>: <action>: <cause>", the cause being strerror(errno_value), e.g.
// "out/pairs/000003/masks.exr: cannot write: No space left on device".
[[noreturn]] void throw_system_error(const std::string& path, const std::string& action, int errno_value);

[[noreturn]] void check_failed(const char* expr, const char* file, int line, const std::string& msg);

}  // namespace adf

#define ADF_CHECK(cond, msg)                                           \
  do {                                                                 \
    if (!(cond)) ::adf::check_failed(#cond, __FILE__, __LINE__, (msg)); \
  } while (0)
