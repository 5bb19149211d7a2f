#include "core/base/json_arrays.h"

#include <QString>

namespace eq {

QJsonArray toJsonArray(const Eigen::VectorXd& v) {
  QJsonArray a;
  for (Eigen::Index i = 0; i < v.size(); ++i) a.append(v[i]);
  return a;
}
QJsonArray toJsonArray(const std::vector<int>& v) {
  QJsonArray a;
  for (int x : v) a.append(x);
  return a;
}
QJsonArray toJsonArray(const std::vector<double>& v) {
  QJsonArray a;
  for (double x : v) a.append(x);
  return a;
}
QJsonArray toJsonArray(const std::vector<std::string>& v) {
  QJsonArray a;
  for (const std::string& s : v) a.append(QString::fromStdString(s));
  return a;
}

}  // namespace eq
