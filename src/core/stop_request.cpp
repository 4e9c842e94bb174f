#include "adf/core/stop_request.h"

#include <atomic>
#include <signal.h>

#include <csignal>

namespace adf {
namespace {

std::atomic<int> requested_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the handler may only touch a lock-free atomic");

extern "C" void on_stop_signal(int signal) {
  int none = 0;
  if (!requested_signal.compare_exchange_strong(none, signal)) {
    // The second signal: its default action, now.
    std::signal(signal, SIG_DFL);
    std::raise(signal);
  }
}

}  // namespace

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // reads and writes in flight go on; the loops poll the request
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
}

bool stop_requested() { return requested_signal.load(std::memory_order_relaxed) != 0; }

int stop_signal() { return requested_signal.load(std::memory_order_relaxed); }

const char* stop_signal_name() {
  switch (stop_signal()) {
    case SIGTERM: return "SIGTERM";
    case SIGINT: return "SIGINT";
    default: return "";
  }
}

void clear_stop_request() { requested_signal.store(0); }

void throw_if_stop_requested(const std::string& what, const std::string& resume) {
  if (stop_requested()) throw Interrupted(what + ": stopped by " + stop_signal_name() + "; " + resume);
}

}  // namespace adf
