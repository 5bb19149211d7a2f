#include "core/base/number_text.h"

#include <sstream>

namespace eq {

std::string numberText(double value) {
  std::ostringstream s;
  s.precision(10);
  s << value;
  return s.str();
}

}  // namespace eq
