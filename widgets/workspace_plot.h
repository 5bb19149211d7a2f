// WorkspacePlot (paper Fig. 5a): the sampled equilibria in the hand plane (with and without
// exploration noise), the training targets, x0, the evaluation grid with the reached points of
// the last grid evaluation, and the hand path of the last circle evaluation.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/eval/evaluation.h"
#include "core/learn/babbler.h"
#include "widgets/eq_plot.h"

namespace eq {

class WorkspacePlot : public EqPlot {
  Q_OBJECT

 public:
  explicit WorkspacePlot(QWidget* parent = nullptr);

  /// A new session: targets, grid, x0 and the dataset so far.
  void setSession(const std::vector<Eigen::Vector2d>& training_targets,
                  const std::vector<Eigen::Vector2d>& grid_targets, const Eigen::Vector2d& x0_m,
                  const std::vector<Sample>& samples);
  void appendSample(const Sample& sample);
  void setGridResult(const GridEvaluation& grid);
  void setCircleResult(const CircleEvaluation& circle);
  int sampleCount() const { return static_cast<int>(samples_.size()); }
  QString csv() const override;

 protected:
  void autoRange() override;

 private:
  QCPGraph* scatter(const QColor& color, QCPScatterStyle::ScatterShape shape, double size,
                    const QString& name);
  void rebuildSamples();

  std::vector<Sample> samples_;
  std::vector<Eigen::Vector2d> training_, grid_;
  GridEvaluation grid_result_;
  CircleEvaluation circle_;
  QCPGraph *training_graph_, *noisy_graph_, *clean_graph_, *grid_graph_, *reached_graph_,
      *x0_graph_;
  QCPCurve* circle_curve_;
  std::vector<QCPItemLine*> error_lines_;
};

}  // namespace eq
