#include "core/base/field_table.h"

#include "core/base/number_text.h"

#include <cmath>
#include <stdexcept>

namespace eq {

namespace field_detail {
// the one degree conversion of every table (the struct holds radians)
constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
double toFile(const FieldInfo& f, double v) { return f.degrees ? v / kRadPerDeg : v; }
double fromFile(const FieldInfo& f, double v) { return f.degrees ? v * kRadPerDeg : v; }
}  // namespace field_detail

std::string FieldInfo::rangeText() const {
  if (kind == FieldKind::Flag) return "true or false";
  std::string text = isList() ? "comma-separated, each " : "";
  text += isInteger() ? "an integer" : "a number";
  text += " in [" + numberText(min) + ", " + numberText(max) + "]";
  if (*unit) text += std::string(" (") + unit + ")";
  return text;
}

void checkFieldValues(const FieldInfo& f, const std::vector<double>& values,
                      const std::string& prefix) {
  if (f.kind == FieldKind::Flag) return;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = values[i];
    if (std::isfinite(v) && v >= f.min && v <= f.max) continue;
    const std::string index = f.isList() ? "[" + std::to_string(i) + "]" : "";
    throw std::invalid_argument(prefix + "." + f.key + index + " = " + numberText(v) +
                                " is out of range [" + numberText(f.min) + ", " +
                                numberText(f.max) + "]" +
                                (*f.unit ? std::string(" ") + f.unit : std::string()));
  }
}

}  // namespace eq
