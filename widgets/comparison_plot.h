// ComparisonPlot (paper Fig. 6): grid reaching error (mean +- sd, mm) and mean stimulation of each
// learning method after the same budget of samples.
#pragma once

#include <vector>

#include "core/session/session_types.h"
#include "widgets/eq_plot.h"

namespace eq {

class ComparisonPlot : public EqPlot {
  Q_OBJECT

 public:
  explicit ComparisonPlot(QWidget* parent = nullptr);
  void setResults(const std::vector<MethodResult>& results);
  int methodCount() const { return static_cast<int>(results_.size()); }
  QString csv() const override;

 protected:
  void autoRange() override;

 private:
  std::vector<MethodResult> results_;
  QCPBars *error_, *stimulation_;
  QCPErrorBars* sd_;
  QCPTextElement* caption_;
};

}  // namespace eq
