#include "widgets/plot_export.h"

#include <QFileInfo>
#include <QSaveFile>

#include "widgets/eq_plot.h"

namespace eq {

bool exportPlot(EqPlot& plot, const QString& path, QString* error, int width_px, int height_px) {
  const QString suffix = QFileInfo(path).suffix().toLower();
  bool ok = false;
  if (suffix == "png" || suffix == "pdf") {
    // the ranges for the export's size: a circle stays a circle in an image of another shape
    plot.prepareExport(QSize(width_px, height_px));
    ok = suffix == "png" ? plot.savePng(path, width_px, height_px)
                         : plot.savePdf(path, width_px, height_px);
    plot.restoreAfterExport();
  } else if (suffix == "csv") {
    QSaveFile f(path);
    ok = f.open(QIODevice::WriteOnly | QIODevice::Text) && f.write(plot.csv().toUtf8()) >= 0 &&
         f.commit();
  } else {
    if (error) *error = QObject::tr("%1: unknown format (use .png, .pdf or .csv)").arg(path);
    return false;
  }
  if (!ok && error) *error = QObject::tr("%1: cannot be written").arg(path);
  return ok;
}

}  // namespace eq
