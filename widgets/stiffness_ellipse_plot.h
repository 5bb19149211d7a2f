// StiffnessEllipsePlot: hand stiffness ellipses F = K d for unit displacements d [N/m], the live
// one at the current posture and reference ones (e.g. after 0, 100, 200 nullspace projections).
#pragma once

#include <QString>
#include <utility>
#include <vector>

#include "core/plant/settle.h"
#include "widgets/eq_plot.h"

namespace eq {

class StiffnessEllipsePlot : public EqPlot {
  Q_OBJECT

 public:
  explicit StiffnessEllipsePlot(QWidget* parent = nullptr);

  /// The stiffness at the current posture; `ok` false clears it.
  void setCurrent(const StiffnessResult& stiffness, const QString& label);
  /// Reference ellipses (replaces the previous ones).
  void setReferences(const std::vector<std::pair<QString, StiffnessResult>>& references);
  bool hasCurrent() const { return current_.ok; }
  QString csv() const override;

 protected:
  void autoRange() override;

 private:
  void rebuild();
  StiffnessResult current_;
  QString current_label_;
  std::vector<std::pair<QString, StiffnessResult>> references_;
  std::vector<QCPCurve*> curves_;
  QCPTextElement* caption_;
};

}  // namespace eq
