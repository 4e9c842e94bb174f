#include "adf/field/sample_spacing.h"

#include "adf/core/error.h"

#include <string>

namespace adf::field {

void SampleSpacing::check() const {
  const std::string what = "sample spacing";
  if (!(dt_min > 0.0f && std::isfinite(dt_min)))
    throw_input_error(what, "dt_min", "expected a finite step > 0, got " + std::to_string(dt_min));
  if (!(cone_angle >= 0.0f && std::isfinite(cone_angle)))
    throw_input_error(what, "cone_angle", "expected >= 0, got " + std::to_string(cone_angle));
  if (!(contracted_dt >= 0.0f && std::isfinite(contracted_dt)))
    throw_input_error(what, "contracted_dt", "expected >= 0, got " + std::to_string(contracted_dt));
  if (!(dt_max >= dt_min))
    throw_input_error(what, "dt_max", "expected >= dt_min, got " + std::to_string(dt_max));
}

}  // namespace adf::field
