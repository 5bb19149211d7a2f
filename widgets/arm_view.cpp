#include "widgets/arm_view.h"

#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>

namespace eq {
namespace {

// activation 0 -> pale grey-blue, 1 -> saturated red
QColor activationColor(double a) {
  a = std::clamp(a, 0.0, 1.0);
  const QColor lo(150, 170, 200), hi(220, 30, 30);
  return QColor::fromRgbF(lo.redF() + a * (hi.redF() - lo.redF()),
                          lo.greenF() + a * (hi.greenF() - lo.greenF()),
                          lo.blueF() + a * (hi.blueF() - lo.blueF()));
}

}  // namespace

ArmView::ArmView(QWidget* parent) : QWidget(parent) {
  setMouseTracking(false);
  setCursor(Qt::CrossCursor);
  setToolTip(tr("Click to reach a target; drag to reach a sequence of targets."));
  setAttribute(Qt::WA_OpaquePaintEvent);
  path_timer_.setInterval(33);  // 30 frames per second
  connect(&path_timer_, &QTimer::timeout, this, &ArmView::advancePath);
}

void ArmView::playPath(const std::vector<double>& time_s,
                       const std::vector<Eigen::Vector2d>& hand_m,
                       const std::vector<Eigen::Vector2d>& reference_m, double speed,
                       const std::vector<double>& frame_times_s,
                       const std::vector<PlantSnapshot>& frames) {
  frame_t_s_ = frame_times_s;
  frames_ = frames;
  frames_.resize(std::min(frames.size(), frame_times_s.size()));
  frame_t_s_.resize(frames_.size());
  has_after_path_ = false;
  path_t_s_ = time_s;
  path_m_ = hand_m;
  path_t_s_.resize(std::min(time_s.size(), hand_m.size()));
  path_m_.resize(path_t_s_.size());
  reference_m_ = reference_m;
  path_speed_ = speed;
  path_shown_ = 0;
  path_clock_.start();
  if (speed <= 0 || path_m_.empty()) {
    path_shown_ = static_cast<int>(path_m_.size());
    if (!frames_.empty()) body_ = frames_.back();
    endFrames();
    update();
    emit pathPlayed();
    return;
  }
  if (!frames_.empty()) body_ = frames_.front();
  path_timer_.start();
  update();
}

void ArmView::endFrames() {
  frames_.clear();
  frame_t_s_.clear();
  if (has_after_path_) body_ = after_path_;
  has_after_path_ = false;
}

void ArmView::advancePath() {
  // every point whose time has come (the path's times start near 0)
  const double t =
      path_speed_ * path_clock_.elapsed() / 1000.0 + (path_t_s_.empty() ? 0 : path_t_s_[0]);
  while (path_shown_ < int(path_t_s_.size()) && path_t_s_[path_shown_] <= t) ++path_shown_;
  // the arm at the last frame whose time has come
  const auto next = std::upper_bound(frame_t_s_.begin(), frame_t_s_.end(), t);
  if (next != frame_t_s_.begin()) body_ = frames_[(next - frame_t_s_.begin()) - 1];
  update();
  if (path_shown_ >= int(path_t_s_.size())) {
    path_timer_.stop();
    endFrames();
    emit pathPlayed();
  }
}

void ArmView::addStiffnessEllipse(const Eigen::Vector2d& center_m, const Eigen::Matrix2d& K,
                                  const QString& label, double m_per_N_per_m) {
  ellipses_.push_back({center_m, K, label, m_per_N_per_m});
  update();
}

void ArmView::clearPath() {
  path_timer_.stop();
  endFrames();
  ellipses_.clear();
  path_t_s_.clear();
  path_m_.clear();
  reference_m_.clear();
  path_shown_ = 0;
  update();
}

void ArmView::setSnapshot(const PlantSnapshot& snapshot) {
  if (!frames_.empty()) {  // a played path moves the arm: this one is shown after it
    after_path_ = snapshot;
    has_after_path_ = true;
    return;
  }
  body_ = snapshot;
  update();
}

void ArmView::setReferencePostures(const PlantSnapshot& rest, const PlantSnapshot& u0_posture) {
  rest_ = rest;
  u0_ = u0_posture;
  has_rest_ = true;
  fitView();
  update();
}

void ArmView::setShowRest(bool show) {
  show_rest_ = show;
  fitView();
  update();
}

void ArmView::setShowU0(bool show) {
  show_u0_ = show;
  update();
}

void ArmView::setTrainingTargets(const std::vector<Eigen::Vector2d>& targets) {
  training_ = targets;
  fitView();
  update();
}

void ArmView::setGridTargets(const std::vector<Eigen::Vector2d>& targets) {
  grid_ = targets;
  update();
}

void ArmView::setEquilibria(const std::vector<Eigen::Vector2d>& points) {
  equilibria_ = points;
  update();
}

void ArmView::appendEquilibrium(const Eigen::Vector2d& point) {
  equilibria_.push_back(point);
  update();
}

void ArmView::setTarget(const Eigen::Vector2d& x_ref_m, bool reachable) {
  has_target_ = true;
  target_ = x_ref_m;
  target_reachable_ = reachable;
  update();
}

void ArmView::clearTarget() {
  has_target_ = false;
  update();
}

void ArmView::setHint(const QString& hint) {
  hint_ = hint;
  update();
}

void ArmView::setViewBox(const QRectF& box_m) {
  box_ = box_m;
  update();
}

void ArmView::fitView() {
  // everything the arm can show: both reference postures, muscle anchors and the targets
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  auto add = [&](const Eigen::Vector2d& p) {
    x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
  };
  // the rest posture (hanging) only when it is shown: it would leave half the view empty
  std::vector<const PlantSnapshot*> postures{&u0_};
  if (show_rest_) postures.push_back(&rest_);
  for (const PlantSnapshot* s : postures) {
    for (const Eigen::Vector2d& p : s->skeleton_points_m) add(p);
    for (const MusclePathSnapshot& m : s->muscles)
      for (const Eigen::Vector2d& p : m.points_m) add(p);
  }
  for (const Eigen::Vector2d& p : training_) add(p);
  if (x1 < x0) return;
  // the hand can reach a little beyond; keep room for the labels
  const double reach = std::max(x1 - x0, y1 - y0);
  const double m = 0.18 * reach;
  box_ = QRectF(x0 - m, y0 - m, x1 - x0 + 2 * m, y1 - y0 + 2 * m);
}

double ArmView::scale() const {
  return std::min(width() / std::max(box_.width(), 1e-9), height() / std::max(box_.height(), 1e-9));
}

QPointF ArmView::toScreen(const Eigen::Vector2d& p) const {
  const double s = scale();
  const double ox = 0.5 * (width() - s * box_.width()), oy = 0.5 * (height() - s * box_.height());
  return {ox + (p.x() - box_.x()) * s, oy + (box_.y() + box_.height() - p.y()) * s};
}

Eigen::Vector2d ArmView::toWorld(const QPointF& q) const {
  const double s = scale();
  const double ox = 0.5 * (width() - s * box_.width()), oy = 0.5 * (height() - s * box_.height());
  return {box_.x() + (q.x() - ox) / s, box_.y() + box_.height() - (q.y() - oy) / s};
}

QFont ArmView::labelFont() const {
  QFont small = font();
  small.setPointSizeF(std::max(6.0, small.pointSizeF() - 1.5));
  return small;
}

std::vector<std::pair<QString, QRectF>> ArmView::muscleLabels(const QFontMetrics& metrics) const {
  // muscles that share a path (the robot's SA and BI) would print their names on top of each
  // other: move a label down until it overlaps none placed before
  std::vector<std::pair<QString, QRectF>> placed;
  for (const MusclePathSnapshot& m : body_.muscles) {
    if (m.points_m.size() < 2) continue;
    const Eigen::Vector2d mid = 0.5 * (m.points_m[0] + m.points_m[1]);
    const QString name = QString::fromStdString(m.name);
    QRectF box(toScreen(mid) + QPointF(4, -4 - metrics.ascent()),
               QSizeF(metrics.horizontalAdvance(name), metrics.height()));
    for (int tries = 0; tries < 8; ++tries) {
      const bool overlaps = std::any_of(placed.begin(), placed.end(),
                                        [&](const auto& r) { return r.second.intersects(box); });
      if (!overlaps) break;
      box.translate(0, box.height());
    }
    placed.emplace_back(name, box);
  }
  return placed;
}

std::vector<std::pair<QString, QRectF>> ArmView::muscleLabelBoxes() const {
  return muscleLabels(QFontMetrics(labelFont()));
}

void ArmView::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.fillRect(rect(), QColor(250, 250, 252));
  const double s = scale();
  auto px = [&](double metres) { return std::max(1.0, metres * s); };

  // workspace overlays: training targets, sampled equilibria, evaluation grid
  p.setPen(Qt::NoPen);
  p.setBrush(QColor(90, 150, 230, 110));
  for (const Eigen::Vector2d& t : training_) p.drawEllipse(toScreen(t), 2.0, 2.0);
  p.setBrush(QColor(240, 140, 40, 150));
  for (const Eigen::Vector2d& e : equilibria_) p.drawEllipse(toScreen(e), 2.2, 2.2);
  p.setBrush(Qt::NoBrush);
  p.setPen(QPen(QColor(130, 60, 170), 1.2));
  for (const Eigen::Vector2d& g : grid_)
    p.drawRect(QRectF(toScreen(g) - QPointF(3, 3), QSizeF(6, 6)));

  // ghosts of the reference postures
  auto ghost = [&](const PlantSnapshot& g, const QColor& c) {
    if (g.skeleton_points_m.size() < 2) return;
    p.setPen(QPen(c, 3, Qt::DashLine, Qt::RoundCap));
    for (size_t i = 1; i < g.skeleton_points_m.size(); ++i)
      p.drawLine(toScreen(g.skeleton_points_m[i - 1]), toScreen(g.skeleton_points_m[i]));
  };
  if (has_rest_ && show_rest_) ghost(rest_, QColor(120, 120, 120, 140));
  if (has_rest_ && show_u0_) ghost(u0_, QColor(60, 150, 90, 150));

  // the body: muscles under the bones, coloured and thickened by activation
  for (const MusclePathSnapshot& m : body_.muscles) {
    if (m.points_m.size() < 2) continue;
    QPainterPath path(toScreen(m.points_m[0]));
    for (size_t i = 1; i < m.points_m.size(); ++i) path.lineTo(toScreen(m.points_m[i]));
    p.setPen(QPen(activationColor(m.activation), 2.0 + 6.0 * std::clamp(m.activation, 0.0, 1.0),
                  Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
    p.setBrush(Qt::NoBrush);
    p.drawPath(path);
  }
  const std::vector<Eigen::Vector2d>& sk = body_.skeleton_points_m;
  p.setPen(QPen(QColor(70, 70, 80), px(0.022), Qt::SolidLine, Qt::RoundCap));
  for (size_t i = 1; i < sk.size(); ++i) p.drawLine(toScreen(sk[i - 1]), toScreen(sk[i]));
  p.setPen(QPen(QColor(40, 40, 40), 1.5));
  p.setBrush(Qt::white);
  for (size_t i = 0; i + 1 < sk.size(); ++i) p.drawEllipse(toScreen(sk[i]), px(0.014), px(0.014));
  if (!sk.empty()) {
    p.setBrush(QColor(30, 30, 30));
    p.drawEllipse(toScreen(body_.hand_m), px(0.011), px(0.011));
  }
  // muscle names at the middle of each path
  p.setPen(QColor(60, 60, 60));
  const QFont small = labelFont();
  p.setFont(small);
  for (const auto& [name, box] : muscleLabels(p.fontMetrics()))
    p.drawText(box.bottomLeft() - QPointF(0, p.fontMetrics().descent()), name);

  // a played path: the reference loop, the hand's trail so far and the hand on it
  if (!reference_m_.empty()) {
    QPainterPath loop(toScreen(reference_m_.front()));
    for (const Eigen::Vector2d& r : reference_m_) loop.lineTo(toScreen(r));
    loop.closeSubpath();
    p.setPen(QPen(QColor(20, 150, 60), 1.5, Qt::DashLine));
    p.setBrush(Qt::NoBrush);
    p.drawPath(loop);
  }
  if (path_shown_ > 1) {
    QPainterPath trail(toScreen(path_m_.front()));
    for (int i = 1; i < path_shown_; ++i) trail.lineTo(toScreen(path_m_[i]));
    p.setPen(QPen(QColor(200, 40, 30), 2.0));
    p.setBrush(Qt::NoBrush);
    p.drawPath(trail);
    p.setBrush(QColor(200, 40, 30));
    p.drawEllipse(toScreen(path_m_[path_shown_ - 1]), 4.0, 4.0);
  }

  // stiffness ellipses of an evaluation, one per batch of projections, pale to dark
  const QColor blues[] = {QColor(150, 190, 240), QColor(70, 130, 210), QColor(20, 60, 150),
                          QColor(10, 30, 90)};
  for (size_t i = 0; i < ellipses_.size(); ++i) {
    const Ellipse& e = ellipses_[i];
    QPainterPath outline;
    for (int j = 0; j <= 72; ++j) {
      const double a = 2 * M_PI * j / 72;
      const Eigen::Vector2d f = e.K_N_per_m * Eigen::Vector2d(std::cos(a), std::sin(a));
      const QPointF q = toScreen(e.center_m + e.m_per_N_per_m * f);
      if (j == 0)
        outline.moveTo(q);
      else
        outline.lineTo(q);
    }
    const QColor c = blues[std::min<size_t>(i, 3)];
    p.setPen(QPen(c, 2.0));
    p.setBrush(Qt::NoBrush);
    p.drawPath(outline);
    // the label at the ellipse's top, the latest one over the others
    // beside the ellipse, on the side with room
    const QRectF bounds = outline.boundingRect();
    const double text_px = p.fontMetrics().horizontalAdvance(e.label);
    const double x =
        bounds.right() + 4 + text_px > width() ? bounds.left() - 4 - text_px : bounds.right() + 4;
    p.setPen(c.darker(130));
    p.drawText(QPointF(x, bounds.top() + 12 * (1 + i)), e.label);
  }

  // the target: a crosshair, red and labelled when the model cannot reach it
  if (has_target_) {
    const QPointF c = toScreen(target_);
    const QColor col = target_reachable_ ? QColor(20, 150, 60) : QColor(210, 30, 30);
    p.setPen(QPen(col, 2));
    p.setBrush(Qt::NoBrush);
    p.drawEllipse(c, 8, 8);
    p.drawLine(c - QPointF(13, 0), c + QPointF(13, 0));
    p.drawLine(c - QPointF(0, 13), c + QPointF(0, 13));
    // labels beside the crosshair, on the side with room
    const double side = c.x() + 110 > width() ? -110 : 14;
    // on a light plate: the labels sit over the grid and the sample dots
    auto label = [&](const QPointF& at, const QString& text) {
      const QRectF box =
          QRectF(p.fontMetrics().boundingRect(text)).translated(at).adjusted(-3, -1, 3, 1);
      p.fillRect(box, QColor(255, 255, 255, 210));
      p.drawText(at, text);
    };
    if (!target_reachable_) label(c + QPointF(side, -10), tr("unreachable"));
    if (!sk.empty()) {
      const double err_mm = 1e3 * (body_.hand_m - target_).norm();
      label(c + QPointF(side, 18), tr("hand %1 mm away").arg(err_mm, 0, 'f', 1));
    }
  }

  // header: time and hand position; a legend for the overlays
  p.setFont(font());
  p.setPen(QColor(40, 40, 40));
  if (!sk.empty())
    p.drawText(QPointF(10, 20), QString("t = %1 s    hand (%2, %3) m")
                                    .arg(body_.time_s, 0, 'f', 2)
                                    .arg(body_.hand_m.x(), 0, 'f', 3)
                                    .arg(body_.hand_m.y(), 0, 'f', 3));
  else
    p.drawText(QPointF(10, 20), tr("no plant yet: open or create a project"));
  if (!hint_.isEmpty()) {
    // on a pale plate, wrapped to the view's width
    const QRectF area(10, 30, std::max(100, width() - 20), 60);
    const QRectF box = p.boundingRect(area, Qt::TextWordWrap, hint_).adjusted(-5, -3, 5, 3);
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(255, 244, 214, 235));
    p.drawRoundedRect(box, 4, 4);
    p.setPen(QColor(90, 60, 10));
    p.drawText(area, Qt::TextWordWrap, hint_);
  }
  const struct {
    QColor color;
    QString text;
  } legend[] = {
      {QColor(90, 150, 230), tr("training targets")},
      {QColor(240, 140, 40), tr("sampled equilibria")},
      {QColor(130, 60, 170), tr("evaluation grid")},
      {QColor(60, 150, 90), tr("u0 posture")},
  };
  double y = height() - 12 - 16 * 3;
  p.setFont(small);
  for (const auto& l : legend) {
    p.setPen(Qt::NoPen);
    p.setBrush(l.color);
    p.drawEllipse(QPointF(16, y - 4), 4, 4);
    p.setPen(QColor(60, 60, 60));
    p.drawText(QPointF(26, y), l.text);
    y += 16;
  }
  // activation colour bar
  const QRectF bar(width() - 150, height() - 26, 120, 10);
  QLinearGradient grad(bar.topLeft(), bar.topRight());
  grad.setColorAt(0, activationColor(0));
  grad.setColorAt(1, activationColor(1));
  p.setPen(Qt::NoPen);
  p.setBrush(grad);
  p.drawRect(bar);
  p.setPen(QColor(60, 60, 60));
  p.drawText(QPointF(bar.left(), bar.top() - 4), tr("activation 0 … 1"));
}

void ArmView::mousePressEvent(QMouseEvent* e) {
  if (e->button() != Qt::LeftButton) return QWidget::mousePressEvent(e);
  pressed_ = true;
  dragging_ = false;
  press_pixel_ = e->pos();
  last_drag_m_ = toWorld(e->pos());
  const Eigen::Vector2d w = last_drag_m_;
  emit targetClicked(QPointF(w.x(), w.y()));
}

void ArmView::mouseMoveEvent(QMouseEvent* e) {
  if (!pressed_) return;
  if (!dragging_ && (e->pos() - press_pixel_).manhattanLength() < 6) return;
  dragging_ = true;
  const Eigen::Vector2d w = toWorld(e->pos());
  if ((w - last_drag_m_).norm() < drag_spacing_m_) return;
  last_drag_m_ = w;
  emit targetDragged(QPointF(w.x(), w.y()));
}

void ArmView::mouseReleaseEvent(QMouseEvent* e) {
  if (e->button() == Qt::LeftButton) pressed_ = dragging_ = false;
}

}  // namespace eq
