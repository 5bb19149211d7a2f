// StimulationBars: the current stimulation per muscle, the policy's u beside the applied u
// (after exploration noise, or after a co-contraction update).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "widgets/eq_plot.h"

namespace eq {

class StimulationBars : public EqPlot {
  Q_OBJECT

 public:
  explicit StimulationBars(QWidget* parent = nullptr);

  void setMuscleNames(const std::vector<std::string>& names);
  /// `u_policy` may be empty (only the applied u is drawn); `label` names the applied u.
  void setStimulation(const Eigen::VectorXd& u_policy, const Eigen::VectorXd& u,
                      const QString& label = QString());
  const Eigen::VectorXd& applied() const { return u_; }
  QString csv() const override;

 protected:
  void autoRange() override;

 private:
  std::vector<std::string> names_;
  Eigen::VectorXd u_policy_, u_;
  QCPBars *policy_bars_, *applied_bars_;
  QCPBarsGroup* group_;
};

}  // namespace eq
