// CocontractionPanel: one slider per muscle for delta_a and one global level (the number of
// nullspace projections, eq. 14) with the feedback term on or off. Every change requests an
// update; the panel shows the projections done, the hand drift in mm and the measured stiffness.
#pragma once

#include <Eigen/Core>
#include <QWidget>
#include <string>
#include <vector>

#include "core/session/session_types.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QPushButton;
class QLabel;
class QSlider;
class QGridLayout;

namespace eq {

class CocontractionPanel : public QWidget {
  Q_OBJECT

 public:
  /// delta_a per slider step and the level range.
  static constexpr double kDeltaStep = 0.01;
  static constexpr int kDeltaSteps = 20;  // sliders span +-0.2
  static constexpr int kMaxLevel = 200;

  explicit CocontractionPanel(QWidget* parent = nullptr);

  void setMuscleNames(const std::vector<std::string>& names);
  /// Defaults from the project (delta_a, gains); sets the sliders without requesting anything.
  void setDefaults(const Eigen::VectorXd& delta_a, double feedback_gain, double nullspace_step);
  /// Shows the worker's progress; a fresh reach (0 projections requested) resets the level.
  void setState(const NullspaceState& state);
  /// Nothing measured yet (a new project, a reset, an evaluation moved the arm): clears the
  /// progress, drift and stiffness lines and sets the level back to 0 without a request.
  void clear();
  /// Says why no stiffness is shown (untrained model, unsettled arm, ...); empty clears it.
  void setStiffnessNote(const QString& note);
  NullspaceRequest request() const;
  QSlider* deltaSlider(int muscle) const { return deltas_.at(muscle); }
  QSlider* levelSlider() const { return level_; }
  QCheckBox* feedbackBox() const { return feedback_; }
  /// Stiffness on command: what is asked for (the minor eigenvalue [N/m] or a scale of the
  /// minor eigenvalue at the walk's start, per stiffenModeBox()), and the button that asks.
  QDoubleSpinBox* minStiffnessBox() const { return min_stiffness_; }
  /// 0: min eigenvalue (N/m), 1: scale of today's stiffness.
  QComboBox* stiffenModeBox() const { return stiffen_mode_; }
  QPushButton* stiffenButton() const { return stiffen_; }

 signals:
  void nullspaceRequested(const eq::NullspaceRequest& request);

 private:
  void changed();
  void updateLabels();
  QGridLayout* grid_;
  std::vector<QSlider*> deltas_;
  std::vector<QLabel*> delta_labels_, muscle_labels_;
  QSlider* level_;
  QLabel *level_label_, *drift_, *progress_, *stiffness_;
  QCheckBox* feedback_;
  void setStiffenMode(int mode);
  QDoubleSpinBox* min_stiffness_;
  QComboBox* stiffen_mode_;
  double asked_N_per_m_{80.0}, asked_scale_{2.0};  ///< each mode keeps its own value
  QPushButton* stiffen_;
  QLabel* stiffen_outcome_;
  double feedback_gain_{0.5}, nullspace_step_{0.01};
  bool quiet_{false};
};

}  // namespace eq
