#include "app/run_files.h"

#include "core/project/atomic_file.h"
#include "core/project/project.h"

#include <QFile>
#include <QStringList>
#include <cstdio>
#include <stdexcept>

namespace eq {

void writeTextFile(const QString& path, const QString& text) {
  writeFileAtomically(path.toStdString(), text.toUtf8());
}

bool OutputFiles::write(const QString& name, const QByteArray& bytes) {
  try {
    writeFileAtomically((dir_ + "/" + name).toStdString(), bytes);
    return true;
  } catch (const WriteError& e) {
    failures_ << QString::fromStdString(e.what());
    return false;
  }
}

bool OutputFiles::saveProject(const QString& name, const Project& project) {
  try {
    eq::saveProject(project, (dir_ + "/" + name).toStdString());
    return true;
  } catch (const WriteError& e) {
    failures_ << QString::fromStdString(e.what());
    return false;
  }
}

void OutputFiles::printFailures(const char* command) const {
  for (const QString& f : failures_)
    std::fprintf(stderr, "equilibria %s: not written: %s\n", command, f.toStdString().c_str());
}

QString vecCsv(const Eigen::VectorXd& v) {
  QStringList parts;
  for (int i = 0; i < v.size(); ++i) parts << QString::number(v[i], 'g', 10);
  return parts.join(',');
}

QString csvHeader(const QString& prefix, int n) {
  QStringList parts;
  for (int i = 0; i < n; ++i) parts << prefix + QString::number(i + 1);
  return parts.join(',');
}

QString datasetCsv(const Dataset& dataset, int m) {
  QString ds = "index," + csvHeader("u", m) + "," + csvHeader("u_policy", m) +
               ",x_m,y_m,x_ref_m,y_ref_m,usable,noisy,settle_time_s\n";
  for (size_t i = 0; i < dataset.samples.size(); ++i) {
    const Sample& s = dataset.samples[i];
    ds += QString("%1,%2,%3,%4,%5,%6,%7,%8\n")
              .arg(i)
              .arg(vecCsv(s.u))
              .arg(vecCsv(s.u_policy))
              .arg(vecCsv(s.x))
              .arg(vecCsv(s.x_ref))
              .arg(s.usable ? 1 : 0)
              .arg(s.noisy ? 1 : 0)
              .arg(s.settle_time_s);
  }
  return ds;
}

QString gridCsv(const std::vector<ReachResult>& reaches, int m) {
  QString gc = "order,x_ref_m,y_ref_m,x_m,y_m,error_mm,settled," + csvHeader("u", m) + "\n";
  for (size_t i = 0; i < reaches.size(); ++i) {
    const ReachResult& r = reaches[i];
    gc += QString("%1,%2,%3,%4,%5,%6\n")
              .arg(i)
              .arg(vecCsv(r.x_ref))
              .arg(vecCsv(r.x))
              .arg(1e3 * r.error_m)
              .arg(r.settled ? 1 : 0)
              .arg(vecCsv(r.u));
  }
  return gc;
}

}  // namespace eq
