// ReachPanel: how a clicked target is reached (feedback steps of eq. 8 and their gain, playback
// speed of the simulated transient) and the error after each phase of the last reach.
#pragma once

#include <Eigen/Core>
#include <QWidget>

#include "core/session/session_types.h"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QListWidget;
class QSpinBox;

namespace eq {

class ReachPanel : public QWidget {
  Q_OBJECT

 public:
  explicit ReachPanel(QWidget* parent = nullptr);

  /// A request for `x_ref_m` with the panel's options.
  ReachRequest makeRequest(const Eigen::Vector2d& x_ref_m) const;
  /// Playback speed factor (1 = real time; 0 = instant).
  double playbackSpeed() const;
  void setFeedbackSteps(int steps);
  /// A phase was shown: adds "policy: 12.3 mm" / "feedback 2: 0.4 mm".
  void addPhase(const ReachPhase& phase);
  /// A new target: clears the list.
  void startTarget(const Eigen::Vector2d& x_ref_m);
  /// No target, no phases (a new project, a reset, an evaluation moved the arm).
  void clear();
  /// What the model has learnt from: below kFewSamples a reach is a guess, and the panel says
  /// so ("1 sample: babble first"). `noisy_plant`: the plant has sensor noise or hysteresis, so
  /// feedback steps can raise the error; the panel explains it when they do.
  void setModelState(int samples, bool noisy_plant);
  bool modelUntrained() const { return samples_ < kFewSamples; }
  static constexpr int kFewSamples = 20;

 signals:
  void playbackSpeedChanged(double factor);

 private:
  QSpinBox* steps_;
  QDoubleSpinBox* gain_;
  QComboBox* speed_;
  QLabel *model_, *target_;
  QListWidget* phases_;
  int samples_{0};
  bool noisy_plant_{false};
  double policy_error_m_{0.0};
};

}  // namespace eq
