// AntagonistScatter (paper Fig. 5b): the stimulations of an antagonist pair (elbow flexor vs
// extensor by default) over the dataset; goal-directed babbling reveals their anti-correlation.
#pragma once

#include <string>
#include <vector>

#include "core/learn/babbler.h"
#include "widgets/eq_plot.h"

namespace eq {

class AntagonistScatter : public EqPlot {
  Q_OBJECT

 public:
  explicit AntagonistScatter(QWidget* parent = nullptr);

  /// The pair plotted: muscle indices and names.
  void setPair(int first, int second, const QString& first_name, const QString& second_name);
  void setSamples(const std::vector<Sample>& samples);
  void appendSample(const Sample& sample);
  int pointCount() const { return static_cast<int>(points_.size()); }
  QString csv() const override;

 protected:
  void autoRange() override;

 private:
  void add(const Sample& s);
  int first_{0}, second_{1};
  QString first_name_{"EF"}, second_name_{"EE"};
  std::vector<std::pair<double, double>> points_;
  QCPGraph *noisy_, *clean_;
};

}  // namespace eq
