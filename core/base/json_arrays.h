// JSON arrays from vectors, one copy for the project files, the robot protocol and the reports.
#pragma once

#include <Eigen/Core>
#include <QJsonArray>
#include <string>
#include <vector>

namespace eq {

QJsonArray toJsonArray(const Eigen::VectorXd& v);
QJsonArray toJsonArray(const std::vector<int>& v);
QJsonArray toJsonArray(const std::vector<double>& v);
QJsonArray toJsonArray(const std::vector<std::string>& v);

}  // namespace eq
