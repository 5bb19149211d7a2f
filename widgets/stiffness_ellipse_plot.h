// StiffnessEllipsePlot: hand stiffness ellipses F = K d for unit displacements d [N/m], the live
// one at the current posture and reference ones (e.g. after 0, 100, 200 nullspace projections).
#pragma once

#include <QString>
#include <QTimer>
#include <utility>
#include <vector>

#include "core/plant/settle.h"
#include "widgets/eq_plot.h"

namespace eq {

class StiffnessEllipsePlot : public EqPlot {
  Q_OBJECT

 public:
  explicit StiffnessEllipsePlot(QWidget* parent = nullptr);

  /// The stiffness at the current posture; `ok` false clears it and shows `label` (why there is
  /// none) in its place.
  void setCurrent(const StiffnessResult& stiffness, const QString& label);
  /// Reference ellipses (replaces the previous ones).
  void setReferences(const std::vector<std::pair<QString, StiffnessResult>>& references);
  /// The same, one ellipse every `interval_ms` (the stiffness growing batch by batch of
  /// projections); referencesPlayed() follows the last.
  void playReferences(const std::vector<std::pair<QString, StiffnessResult>>& references,
                      int interval_ms = 700);
  int referenceCount() const { return static_cast<int>(references_.size()); }
  bool hasCurrent() const { return current_.ok; }
  QString csv() const override;

 signals:
  /// One more reference of playReferences() is drawn (index into the list played).
  void referenceShown(int index, const QString& label, const eq::StiffnessResult& stiffness);
  void referencesPlayed();

 protected:
  void autoRange() override;

 private:
  void rebuild();
  StiffnessResult current_;
  QString current_label_;
  std::vector<std::pair<QString, StiffnessResult>> references_, pending_;
  QTimer play_timer_;
  std::vector<QCPCurve*> curves_;
  QCPTextElement* caption_;
};

}  // namespace eq
