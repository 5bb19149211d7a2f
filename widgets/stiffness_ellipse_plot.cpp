#include "widgets/stiffness_ellipse_plot.h"

#include <algorithm>
#include <cmath>

namespace eq {
namespace {

// QCPTextElement does not wrap: a caption wider than a narrow plot would push the axes aside
QString wrapToWidth(const QString& text, const QFontMetrics& metrics, int width_px) {
  QStringList lines;
  QString line;
  for (const QString& word : text.split(' ', Qt::SkipEmptyParts)) {
    const QString longer = line.isEmpty() ? word : line + ' ' + word;
    if (!line.isEmpty() && metrics.horizontalAdvance(longer) > width_px) {
      lines << line;
      line = word;
    } else {
      line = longer;
    }
  }
  if (!line.isEmpty()) lines << line;
  return lines.join('\n');
}

}  // namespace

StiffnessEllipsePlot::StiffnessEllipsePlot(QWidget* parent)
    : EqPlot(tr("Stiffness ellipse"), parent) {
  xAxis->setLabel(tr("Fx (N/m)"));
  yAxis->setLabel(tr("Fy (N/m)"));
  setToolTip(
      tr("<p>Hand stiffness ellipse: the force F = K d for unit hand displacements d, "
         "measured by pushing the settled hand with small forces.</p>"));
  legendBelow(2);
  setEqualAspect(true);  // N/m on both axes: the ellipse's shape is the stiffness's
  // few ticks: five-digit labels side by side would run into each other
  for (QCPAxis* a : {xAxis, yAxis}) {
    a->ticker()->setTickCount(4);
    a->setNumberFormat("g");
    a->setNumberPrecision(4);
  }
  // the numbers in a line above the plot
  caption_ = new QCPTextElement(this, tr("no stiffness measured yet: reach a target"),
                                QFont(font().family(), std::max(7, font().pointSize() - 2)));
  plotLayout()->insertRow(0);
  plotLayout()->addElement(0, 0, caption_);
  connect(&play_timer_, &QTimer::timeout, this, [this] {
    if (pending_.empty()) {
      play_timer_.stop();
      emit referencesPlayed();
      return;
    }
    references_.push_back(pending_.front());
    pending_.erase(pending_.begin());
    rebuild();
    const auto& [label, stiffness] = references_.back();
    emit referenceShown(static_cast<int>(references_.size()) - 1, label, stiffness);
  });
}

void StiffnessEllipsePlot::playReferences(const std::vector<std::pair<QString, StiffnessResult>>& r,
                                          int interval_ms) {
  references_.clear();
  pending_ = r;
  rebuild();
  play_timer_.start(std::max(1, interval_ms));
}

void StiffnessEllipsePlot::setCurrent(const StiffnessResult& stiffness, const QString& label) {
  current_ = stiffness;
  current_label_ = label;
  rebuild();
}

void StiffnessEllipsePlot::setReferences(
    const std::vector<std::pair<QString, StiffnessResult>>& r) {
  play_timer_.stop();
  pending_.clear();
  references_ = r;
  rebuild();
}

void StiffnessEllipsePlot::rebuild() {
  for (QCPCurve* c : curves_) removePlottable(c);
  curves_.clear();
  auto ellipse = [&](const StiffnessResult& s, const QString& name, const QPen& pen) {
    auto* c = new QCPCurve(xAxis, yAxis);
    QVector<double> t, x, y;
    for (int i = 0; i <= 72; ++i) {
      const double a = 2 * M_PI * i / 72;
      const Eigen::Vector2d f = s.stiffness_N_per_m * Eigen::Vector2d(std::cos(a), std::sin(a));
      t << i, x << f.x(), y << f.y();
    }
    c->setData(t, x, y);
    c->setPen(pen);
    c->setName(name);
    curves_.push_back(c);
  };
  const QColor blues[] = {QColor(150, 190, 240), QColor(70, 130, 210), QColor(20, 60, 150),
                          QColor(10, 30, 90)};
  for (size_t i = 0; i < references_.size(); ++i)
    if (references_[i].second.ok)
      ellipse(references_[i].second, references_[i].first,
              QPen(blues[std::min<size_t>(i, 3)], 1.8));
  if (current_.ok) {
    ellipse(current_, current_label_, QPen(QColor(210, 40, 30), 2.4));
    // whole degrees as an integer: no "-0"
    const int axis_deg = static_cast<int>(std::lround(current_.major_axis_angle_rad * 180 / M_PI));
    caption_->setText(tr("%1 / %2 N/m, major axis %3°")
                          .arg(current_.eigenvalues_N_per_m[0], 0, 'f', 0)
                          .arg(current_.eigenvalues_N_per_m[1], 0, 'f', 0)
                          .arg(axis_deg));
  } else {
    caption_->setText(current_label_.isEmpty() ? tr("no stiffness measured yet: reach a target")
                                               : current_label_);
  }
  scheduleReplot();
}

void StiffnessEllipsePlot::autoRange() {
  double r = 10;
  auto grow = [&](const StiffnessResult& s) {
    if (s.ok) r = std::max(r, std::abs(s.eigenvalues_N_per_m[1]));
  };
  grow(current_);
  for (const auto& ref : references_) grow(ref.second);
  // the largest ellipse whole; EqPlot widens one axis for the 1:1 aspect
  yAxis->setRange(-1.15 * r, 1.15 * r);
  xAxis->setRange(-1.15 * r, 1.15 * r);
  caption_->setText(wrapToWidth(caption_->text().replace('\n', ' '), QFontMetrics(caption_->font()),
                                std::max(80, width() - 16)));
  // about one label per 60 pixels: "-1000" labels side by side must not touch
  xAxis->ticker()->setTickCount(std::max(3, axisRect()->width() / 60));
  yAxis->ticker()->setTickCount(std::max(2, axisRect()->height() / 50));
}

QString StiffnessEllipsePlot::csv() const {
  QString out =
      "label,K_xx_N_per_m,K_xy_N_per_m,K_yy_N_per_m,eig_min_N_per_m,eig_max_N_per_m,major_axis_"
      "deg\n";
  auto row = [&](const QString& label, const StiffnessResult& s) {
    if (!s.ok) return;
    const Eigen::Matrix2d& K = s.stiffness_N_per_m;
    out += QString("%1,%2,%3,%4,%5,%6,%7\n")
               .arg(label)
               .arg(K(0, 0))
               .arg(K(0, 1))
               .arg(K(1, 1))
               .arg(s.eigenvalues_N_per_m[0])
               .arg(s.eigenvalues_N_per_m[1])
               .arg(s.major_axis_angle_rad * 180 / M_PI);
  };
  row(current_label_, current_);
  for (const auto& r : references_) row(r.first, r.second);
  return out;
}

}  // namespace eq
