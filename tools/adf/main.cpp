// adf: optical-flow training data from photos of a static scene (the ADFactory method).
#include <cstdio>
#include <exception>

#include "adf/core/error.h"
#include "adf/core/heap.h"
#include "adf/core/stop_request.h"
#include "command.h"

namespace {

// A failure after a stop request (a child such as COLMAP ended by the same signal) is a stop.
int stopped_by_failure(const std::exception& e) {
  std::fprintf(stderr, "adf: stopped by %s: %s\n", adf::stop_signal_name(), e.what());
  return 128 + adf::stop_signal();
}

}  // namespace

int main(int argc, char** argv) {
  adf::use_huge_page_heap(argv);  // core/heap.h (re-executes once)
  adf::keep_large_buffers_on_the_heap();
  adf::install_stop_handlers();  // SIGTERM / SIGINT: stop cleanly, exit 128 + signal (core/stop_request.h)
  CLI::App app{"adf: trustworthy optical-flow training data from photos of a static scene", "adf"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "adf 0.1.0");
  app.option_defaults()->always_capture_default();  // --help shows every default
  adf::cli::setup_all_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  } catch (const adf::Interrupted& e) {
    std::fprintf(stderr, "adf: stopped: %s\n", e.what());
    return 128 + adf::stop_signal();
  } catch (const adf::InputError& e) {
    if (adf::stop_requested()) return stopped_by_failure(e);
    std::fprintf(stderr, "adf: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    if (adf::stop_requested()) return stopped_by_failure(e);
    std::fprintf(stderr, "adf: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
