// Builds the plant a project describes (the only place that knows the concrete plant kinds).
#pragma once

#include <memory>

#include "core/plant/plant.h"
#include "core/project/project.h"

namespace eq {

/// A new plant for `project.plant_kind`. Throws ProjectError for an unknown kind and
/// std::invalid_argument / std::runtime_error from the plant's own validation.
std::unique_ptr<Plant> makePlant(const Project& project);

}  // namespace eq
