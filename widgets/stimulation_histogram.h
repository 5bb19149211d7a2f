// StimulationHistogram: one histogram per muscle of the applied stimulation u over the dataset.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/learn/babbler.h"
#include "widgets/eq_plot.h"

namespace eq {

class StimulationHistogram : public EqPlot {
  Q_OBJECT

 public:
  explicit StimulationHistogram(QWidget* parent = nullptr);

  /// One panel per muscle, `bins` bins on [0, 1].
  void setMuscleNames(const std::vector<std::string>& names, int bins = 10);
  void setSamples(const std::vector<Sample>& samples);
  void appendSample(const Sample& sample);
  /// Count in bin `bin` of muscle `muscle`.
  int count(int muscle, int bin) const { return counts_[muscle][bin]; }
  QString csv() const override;

 protected:
  void autoRange() override;

 private:
  void add(const Eigen::VectorXd& u);
  void push();
  std::vector<std::string> names_;
  int bins_{10};
  std::vector<std::vector<int>> counts_;
  std::vector<QCPBars*> bars_;
};

}  // namespace eq
