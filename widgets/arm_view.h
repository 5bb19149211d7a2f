// ArmView: draws a PlantSnapshot (segments, joints, muscle paths coloured by activation, hand)
// with the current target, training targets, sampled equilibria, evaluation grid and optional
// rest / u0 postures. A click emits the target in metres; a drag emits a sequence of targets.
#pragma once

#include <Eigen/Core>
#include <QPointF>
#include <QElapsedTimer>
#include <QRectF>
#include <QTimer>
#include <QWidget>
#include <vector>

#include "core/plant/plant.h"

namespace eq {

class ArmView : public QWidget {
  Q_OBJECT

 public:
  explicit ArmView(QWidget* parent = nullptr);

  void setSnapshot(const PlantSnapshot& snapshot);
  const PlantSnapshot& snapshot() const { return body_; }
  /// Reference postures, drawn as ghosts when enabled; also fit the view.
  void setReferencePostures(const PlantSnapshot& rest, const PlantSnapshot& u0_posture);
  void setShowRest(bool show);
  void setShowU0(bool show);
  void setTrainingTargets(const std::vector<Eigen::Vector2d>& targets);
  void setGridTargets(const std::vector<Eigen::Vector2d>& targets);
  void setEquilibria(const std::vector<Eigen::Vector2d>& points);
  void appendEquilibrium(const Eigen::Vector2d& point);
  /// The target being reached; `reachable` false draws it as unreachable.
  void setTarget(const Eigen::Vector2d& x_ref_m, bool reachable = true);
  void clearTarget();
  /// Plays a hand path over a reference path (the circle evaluation): the hand's trail grows
  /// at `speed` times real time (<= 0: at once) along `time_s`; pathPlayed() follows. The
  /// reference is drawn as a closed loop of targets. Stays drawn until clearPath().
  /// With `frames` (snapshots at `frame_times_s`, the same clock as `time_s`) the arm moves
  /// with the hand; snapshots set meanwhile are shown when the path ends.
  void playPath(const std::vector<double>& time_s, const std::vector<Eigen::Vector2d>& hand_m,
                const std::vector<Eigen::Vector2d>& reference_m, double speed = 1.0,
                const std::vector<double>& frame_times_s = {},
                const std::vector<PlantSnapshot>& frames = {});
  /// Clears the played path and the stiffness ellipses.
  void clearPath();
  /// A hand stiffness ellipse at `center_m` (the force K d for unit displacements d), drawn
  /// `m_per_N_per_m` metres per N/m; the ellipses of one evaluation share that scale, so a
  /// stiffer batch draws a larger one. Kept until clearPath().
  void addStiffnessEllipse(const Eigen::Vector2d& center_m, const Eigen::Matrix2d& K_N_per_m,
                           const QString& label, double m_per_N_per_m);
  int stiffnessEllipseCount() const { return static_cast<int>(ellipses_.size()); }
  /// The muscle names and where they are drawn [px]: none overlaps another.
  std::vector<std::pair<QString, QRectF>> muscleLabelBoxes() const;
  /// The body drawn now (a frame of a played path, or the last snapshot).
  const PlantSnapshot& shownBody() const { return body_; }
  bool playingPath() const { return path_timer_.isActive(); }
  /// Points of the hand path drawn so far.
  int pathPointsShown() const { return path_shown_; }
  /// A line of guidance under the header (a first-run hint); empty hides it.
  void setHint(const QString& hint);
  QString hint() const { return hint_; }
  /// World rectangle shown [m] (y up); the aspect ratio is kept.
  void setViewBox(const QRectF& box_m);
  QRectF viewBox() const { return box_; }
  /// Minimum distance between consecutive dragged targets [m].
  void setDragSpacing(double metres) { drag_spacing_m_ = metres; }

  QPointF toScreen(const Eigen::Vector2d& p_m) const;
  Eigen::Vector2d toWorld(const QPointF& pixel) const;
  QSize sizeHint() const override { return {640, 560}; }
  QSize minimumSizeHint() const override { return {240, 200}; }

 signals:
  void targetClicked(QPointF x_ref_m);
  /// While dragging: one target every drag spacing along the path.
  void targetDragged(QPointF x_ref_m);
  /// The whole path of playPath() is drawn.
  void pathPlayed();

 protected:
  void paintEvent(QPaintEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;

 private:
  void fitView();
  void advancePath();
  void endFrames();  ///< a played path's frames are done: the last snapshot set is shown
  QFont labelFont() const;
  std::vector<std::pair<QString, QRectF>> muscleLabels(const QFontMetrics& metrics) const;
  double scale() const;

  PlantSnapshot body_, rest_, u0_;
  bool has_rest_{false}, show_rest_{false}, show_u0_{true};
  std::vector<Eigen::Vector2d> training_, grid_, equilibria_;
  bool has_target_{false}, target_reachable_{true};
  Eigen::Vector2d target_{Eigen::Vector2d::Zero()};
  QRectF box_{-0.3, -0.55, 1.05, 0.95};
  bool pressed_{false}, dragging_{false};
  QPointF press_pixel_;
  Eigen::Vector2d last_drag_m_{Eigen::Vector2d::Zero()};
  double drag_spacing_m_{0.01};
  QString hint_;
  struct Ellipse {
    Eigen::Vector2d center_m;
    Eigen::Matrix2d K_N_per_m;
    QString label;
    double m_per_N_per_m;
  };
  std::vector<Ellipse> ellipses_;
  std::vector<double> frame_t_s_;
  std::vector<PlantSnapshot> frames_;
  PlantSnapshot after_path_;  ///< the snapshot set while frames play, shown when they end
  bool has_after_path_{false};
  std::vector<double> path_t_s_;
  std::vector<Eigen::Vector2d> path_m_, reference_m_;
  int path_shown_{0};
  double path_speed_{1.0};
  QElapsedTimer path_clock_;
  QTimer path_timer_;
};

}  // namespace eq
