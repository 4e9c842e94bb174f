// adf: optical-flow training data from photos of a static scene (the ADFactory method).
#include <cstdio>
#include <exception>

#include "adf/core/error.h"
#include "adf/core/heap.h"
#include "command.h"

int main(int argc, char** argv) {
  adf::use_huge_page_heap(argv);  // core/heap.h (re-executes once)
  adf::keep_large_buffers_on_the_heap();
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
  } catch (const adf::InputError& e) {
    std::fprintf(stderr, "adf: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "adf: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
