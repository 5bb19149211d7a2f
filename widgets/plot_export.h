// Writes a plot to a file: PNG or PDF (QCustomPlot's own export) or its data as CSV.
#pragma once

#include <QString>

namespace eq {

class EqPlot;

/// Saves `plot` to `path`; the format follows the suffix (.png, .pdf, .csv). Returns false and
/// sets `error` if the suffix is unknown or the file cannot be written.
bool exportPlot(EqPlot& plot, const QString& path, QString* error = nullptr, int width_px = 1200,
                int height_px = 800);

}  // namespace eq
