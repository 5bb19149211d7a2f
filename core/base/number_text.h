// The one number format of messages and protocol texts: up to 10 significant digits, shortest
// form (0.001, 1e-07, 65535). Project errors, setting tables and the robot protocol use it.
#pragma once

#include <string>

namespace eq {

std::string numberText(double value);

}  // namespace eq
