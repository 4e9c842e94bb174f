#pragma once
// SIGTERM and SIGINT as a request to stop: Slurm's preemption and time limit (SIGTERM, then
// SIGKILL after its grace period), Ctrl-C. The long loops (the bake's pairs, training steps, adf
// run's stages, adf batch's scenes) poll stop_requested(): they start nothing new, finish what is
// in flight (a bake's pairs in flight are written completely), and throw Interrupted; main()
// exits with 128 + the signal (143 for SIGTERM, 130 for SIGINT). A second signal of either kind
// ends the process at once (the signal's default action). Re-running the command resumes.
#include <stdexcept>
#include <string>

namespace adf {

void install_stop_handlers();  // once, at the start of main()
bool stop_requested();
int stop_signal();             // the signal that requested the stop; 0 when none did
const char* stop_signal_name();  // "SIGTERM", "SIGINT" or ""
void clear_stop_request();       // for a caller that has handled the stop (and for tests)

class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws Interrupted("<what>: stopped by SIGTERM; <resume>") when a stop was requested.
void throw_if_stop_requested(const std::string& what, const std::string& resume);

}  // namespace adf
