#include "core/project/field_json.h"

#include <QJsonArray>

namespace eq {

std::vector<double> readFieldValues(JsonReader& r, const FieldInfo& f,
                                    const std::vector<double>& fallback, int controls) {
  switch (f.kind) {
    case FieldKind::Number:
      return {r.number(f.key, fallback.at(0), f.min, f.max)};
    case FieldKind::Integer:
      return {static_cast<double>(r.integer(f.key, static_cast<int>(fallback.at(0)),
                                            static_cast<int>(f.min), static_cast<int>(f.max)))};
    case FieldKind::Flag:
      return {r.boolean(f.key, fallback.at(0) != 0.0) ? 1.0 : 0.0};
    case FieldKind::IntegerList: {
      const std::vector<int> ints(fallback.begin(), fallback.end());
      const std::vector<int> v =
          r.intVector(f.key, ints, static_cast<int>(f.min), static_cast<int>(f.max));
      return std::vector<double>(v.begin(), v.end());
    }
    case FieldKind::NumberList: {
      const int size = f.size == FieldInfo::kPerControl ? controls : f.size;
      const Eigen::VectorXd d = Eigen::Map<const Eigen::VectorXd>(
          fallback.data(), static_cast<Eigen::Index>(fallback.size()));
      const Eigen::VectorXd v = r.vector(f.key, d, size < 0 ? -1 : size, f.min, f.max);
      return std::vector<double>(v.data(), v.data() + v.size());
    }
  }
  return fallback;
}

QJsonValue fieldJsonValue(const FieldInfo& f, const std::vector<double>& values) {
  switch (f.kind) {
    case FieldKind::Number:
      return values.at(0);
    case FieldKind::Integer:
      return static_cast<int>(values.at(0));
    case FieldKind::Flag:
      return values.at(0) != 0.0;
    case FieldKind::IntegerList: {
      QJsonArray a;
      for (double v : values) a.append(static_cast<int>(v));
      return a;
    }
    case FieldKind::NumberList: {
      QJsonArray a;
      for (double v : values) a.append(v);
      return a;
    }
  }
  return QJsonValue();
}

}  // namespace eq
