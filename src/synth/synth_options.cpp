#include "adf/synth/synth_options.h"

#include <string>

#include "adf/core/error.h"

namespace adf {
namespace {
void require(bool ok, const char* field, const std::string& what) {
  if (!ok) throw_input_error("synth options", field, what);
}
}  // namespace

void SynthOptions::check() const {
  require(views >= 2, "--views", "expected at least 2 views, got " + std::to_string(views));
  require(views <= 100000, "--views", "expected at most 100000 views, got " + std::to_string(views));
  require(width >= 8 && width <= 16384, "--width", "expected 8 .. 16384 pixels, got " + std::to_string(width));
  require(height >= 8 && height <= 16384, "--height", "expected 8 .. 16384 pixels, got " + std::to_string(height));
  require(samples >= 1 && samples <= 4096, "--samples", "expected 1 .. 4096 samples per pixel, got " + std::to_string(samples));
  require(layout == "room" || layout == "unbounded", "--layout", "expected room or unbounded, got '" + layout + "'");
  require(texture == "waves" || texture == "noise", "--texture", "expected waves or noise, got '" + texture + "'");
  require(fov_x_deg >= 10.0 && fov_x_deg <= 120.0, "fov_x_deg",
          "expected a horizontal field of view of 10 .. 120 degrees, got " + std::to_string(fov_x_deg));
}

}  // namespace adf
