// One table per config struct (issue 15.1): each setting's file key, member, unit, allowed range
// and meaning are written once, in a table next to the struct. Everything else walks the table:
// the project file reader and writer (core/project/field_json.h), the struct's own validator
// (checkFields below), `--set` and the workbench's fields and tooltips (both through
// core/project/project_settings.h). No other place states a range.
//
// Adding a setting: add the member to the struct, add one line to the struct's table
// (e.g. `field("epochs", &TrainConfig::epochs, 0, 1e5, "", "Training epochs after ...")`),
// and it is read, written, range-checked, settable with --set and known to the workbench.
// Cross-field rules (u_min <= u_max, n1 <= n2) stay in the struct's validator.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace eq {

enum class FieldKind { Number, Integer, Flag, NumberList, IntegerList };

/// What a table says about one setting, independent of the struct it lives in.
struct FieldInfo {
  static constexpr int kAnySize = -1;     ///< a list of any length
  static constexpr int kPerControl = -2;  ///< one entry per control (muscle, unit)

  const char* key{""};  ///< key in its JSON object, e.g. "lambda"
  FieldKind kind{FieldKind::Number};
  double min{0.0}, max{0.0};  ///< allowed range in file units, inclusive (per entry of a list)
  const char* unit{""};       ///< unit of the file value: "m", "s", "deg"; "" dimensionless
  const char* help{""};       ///< one sentence: what the setting does
  int size{kAnySize};         ///< lists: kAnySize, kPerControl or a fixed count
  bool degrees{false};        ///< the struct holds radians, the file degrees
  bool omit_empty{false};     ///< lists: an empty list means "unset" and is not written

  bool isList() const { return kind == FieldKind::NumberList || kind == FieldKind::IntegerList; }
  bool isInteger() const { return kind == FieldKind::Integer || kind == FieldKind::IntegerList; }
  /// "a number in [0, 1] (m)", "comma-separated, each an integer in [1, 100000]", "true or false"
  std::string rangeText() const;
};

/// One setting of struct S: its FieldInfo and the member it reads and writes (exactly one of the
/// member pointers is set; the factory functions below pick it from the member's type).
template <class S>
struct Field : FieldInfo {
  double S::*number{nullptr};
  int S::*integer{nullptr};
  bool S::*flag{nullptr};
  Eigen::VectorXd S::*vector{nullptr};
  Eigen::Vector2d S::*vector2{nullptr};
  std::vector<int> S::*integers{nullptr};
  std::vector<double> S::*numbers{nullptr};
  std::array<double, 4> S::*array4{nullptr};

  Field sized(int n) const {
    Field f = *this;
    f.size = n;
    return f;
  }
  Field perControl() const { return sized(kPerControl); }
  Field inDegrees() const {
    Field f = *this;
    f.degrees = true;
    return f;
  }
  Field omitEmpty() const {
    Field f = *this;
    f.omit_empty = true;
    return f;
  }

  /// The value in file units (degrees where `degrees`), one entry for a scalar.
  std::vector<double> values(const S& s) const;
  /// Sets the member from file-unit values (as many as values() gives, or a list's length).
  void set(S& s, const std::vector<double>& v) const;
};

/// The fields of one JSON object ("links", "noise", ...) of a struct S.
template <class S>
struct FieldGroup {
  const char* key;
  std::vector<Field<S>> fields;
};

namespace field_detail {
template <class S>
Field<S> make(const char* key, FieldKind kind, double min, double max, const char* unit,
              const char* help, int size) {
  Field<S> f;
  f.key = key;
  f.kind = kind;
  f.min = min;
  f.max = max;
  f.unit = unit;
  f.help = help;
  f.size = size;
  return f;
}
double toFile(const FieldInfo& f, double v);
double fromFile(const FieldInfo& f, double v);
}  // namespace field_detail

template <class S>
Field<S> field(const char* key, double S::*m, double min, double max, const char* unit,
               const char* help) {
  Field<S> f = field_detail::make<S>(key, FieldKind::Number, min, max, unit, help, 1);
  f.number = m;
  return f;
}
template <class S>
Field<S> field(const char* key, int S::*m, double min, double max, const char* unit,
               const char* help) {
  Field<S> f = field_detail::make<S>(key, FieldKind::Integer, min, max, unit, help, 1);
  f.integer = m;
  return f;
}
template <class S>
Field<S> flag(const char* key, bool S::*m, const char* help) {
  Field<S> f = field_detail::make<S>(key, FieldKind::Flag, 0, 1, "", help, 1);
  f.flag = m;
  return f;
}
template <class S>
Field<S> field(const char* key, Eigen::VectorXd S::*m, double min, double max, const char* unit,
               const char* help) {
  Field<S> f =
      field_detail::make<S>(key, FieldKind::NumberList, min, max, unit, help, FieldInfo::kAnySize);
  f.vector = m;
  return f;
}
template <class S>
Field<S> field(const char* key, Eigen::Vector2d S::*m, double min, double max, const char* unit,
               const char* help) {
  Field<S> f = field_detail::make<S>(key, FieldKind::NumberList, min, max, unit, help, 2);
  f.vector2 = m;
  return f;
}
template <class S>
Field<S> field(const char* key, std::vector<int> S::*m, double min, double max, const char* unit,
               const char* help) {
  Field<S> f =
      field_detail::make<S>(key, FieldKind::IntegerList, min, max, unit, help, FieldInfo::kAnySize);
  f.integers = m;
  return f;
}
template <class S>
Field<S> field(const char* key, std::vector<double> S::*m, double min, double max, const char* unit,
               const char* help) {
  Field<S> f =
      field_detail::make<S>(key, FieldKind::NumberList, min, max, unit, help, FieldInfo::kAnySize);
  f.numbers = m;
  return f;
}
template <class S>
Field<S> field(const char* key, std::array<double, 4> S::*m, double min, double max,
               const char* unit, const char* help) {
  Field<S> f = field_detail::make<S>(key, FieldKind::NumberList, min, max, unit, help, 4);
  f.array4 = m;
  return f;
}

template <class S>
std::vector<double> Field<S>::values(const S& s) const {
  std::vector<double> v;
  if (number) v.push_back(s.*number);
  if (integer) v.push_back(s.*integer);
  if (flag) v.push_back(s.*flag ? 1.0 : 0.0);
  if (vector) v.assign((s.*vector).data(), (s.*vector).data() + (s.*vector).size());
  if (vector2) v = {(s.*vector2)[0], (s.*vector2)[1]};
  if (integers) v.assign((s.*integers).begin(), (s.*integers).end());
  if (numbers) v = s.*numbers;
  if (array4) v.assign((s.*array4).begin(), (s.*array4).end());
  for (double& x : v) x = field_detail::toFile(*this, x);
  return v;
}

template <class S>
void Field<S>::set(S& s, const std::vector<double>& file_values) const {
  std::vector<double> v = file_values;
  for (double& x : v) x = field_detail::fromFile(*this, x);
  const auto n = static_cast<std::size_t>(v.size());
  if (number && n == 1) s.*number = v[0];
  if (integer && n == 1) s.*integer = static_cast<int>(v[0]);
  if (flag && n == 1) s.*flag = v[0] != 0.0;
  if (vector) s.*vector = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<int>(n));
  if (vector2 && n == 2) s.*vector2 = Eigen::Vector2d(v[0], v[1]);
  if (integers) (s.*integers).assign(v.begin(), v.end());
  if (numbers) s.*numbers = v;
  if (array4 && n == 4)
    for (std::size_t j = 0; j < 4; ++j) (s.*array4)[j] = v[j];
}

/// Throws std::invalid_argument "PREFIX.key = value is out of range [min, max]" (value in file
/// units) if a value of `f` is not finite or outside the field's range.
void checkFieldValues(const FieldInfo& f, const std::vector<double>& values,
                      const std::string& prefix);

/// Range check of every field of `table` in `s` (what a struct's validator calls).
template <class S>
void checkFields(const std::vector<Field<S>>& table, const S& s, const std::string& prefix) {
  for (const Field<S>& f : table) checkFieldValues(f, f.values(s), prefix);
}

}  // namespace eq
