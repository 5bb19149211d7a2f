// Helpers shared by the muscle tests: a minimal reader for the reference CSV files in tests/data
// (header line + comma-separated rows; numbers parsed with QByteArray::toDouble, C locale and
// correctly rounded, so the %.17g values round-trip to the exact doubles), a per-column deviation
// tracker and tolerance checks that print both values on failure.
#pragma once

#include <QByteArray>
#include <QFile>
#include <QList>
#include <QString>
#include <QStringList>
#include <QtTest>
#include <cmath>

namespace eq::test {

struct ReferenceCsv {
  QStringList header;
  QList<QList<QByteArray>> rows;
  QString error;  ///< empty on success

  /// Column index by name, -1 if absent.
  int column(const char* name) const { return header.indexOf(QString::fromLatin1(name)); }
  double number(int row, int col) const { return rows[row][col].toDouble(); }
  QString text(int row, int col) const { return QString::fromLatin1(rows[row][col]); }
};

/// Reads `EQ_TEST_DATA_DIR/<file_name>`.
inline ReferenceCsv readReferenceCsv(const QString& file_name) {
  ReferenceCsv csv;
  QFile file(QStringLiteral(EQ_TEST_DATA_DIR "/") + file_name);
  if (!file.open(QIODevice::ReadOnly | QIODevice::Text)) {
    csv.error = QStringLiteral("cannot open ") + file.fileName();
    return csv;
  }
  bool first = true;
  while (!file.atEnd()) {
    const QByteArray line = file.readLine().trimmed();
    if (line.isEmpty()) continue;
    const QList<QByteArray> cells = line.split(',');
    if (first) {
      for (const QByteArray& c : cells) csv.header << QString::fromLatin1(c);
      first = false;
    } else if (cells.size() != csv.header.size()) {
      csv.error = QStringLiteral("ragged row in ") + file_name + QStringLiteral(": ") +
                  QString::fromLatin1(line);
      return csv;
    } else {
      csv.rows << cells;
    }
  }
  return csv;
}

/// Tracks the worst |x - ref| / (atol + rtol |ref|) of one column.
struct DeviationStat {
  double worst_ratio{-1.0};
  double worst_abs{0.0};
  int worst_row{-1};
  int failures{0};

  /// Returns false if the value is outside the tolerance (NaN counts as outside).
  bool add(double value, double ref, double atol, double rtol, int row) {
    const double dev = std::fabs(value - ref);
    const double ratio = dev / (atol + rtol * std::fabs(ref));
    const bool ok = ratio <= 1.0;
    if (!ok) ++failures;
    if (!(ratio <= worst_ratio)) {
      worst_ratio = ratio;
      worst_abs = dev;
      worst_row = row;
    }
    return ok;
  }
};

/// Half a unit of the last printed digit (plus a hair for the printed value's own rounding).
inline double printed(double unit) { return 0.5 * unit * (1.0 + 1e-9); }

inline QString msg(const char* what, double got, double want) {
  return QStringLiteral("%1: got %2, want %3")
      .arg(QLatin1String(what))
      .arg(got, 0, 'g', 17)
      .arg(want, 0, 'g', 17);
}

}  // namespace eq::test

// fails with both values printed when |x - ref| > tol (tol 0: bit-identical)
#define VERIFY_NEAR(x, ref, tol) \
  QVERIFY2(std::fabs((x) - (ref)) <= (tol), qPrintable(eq::test::msg(#x, (x), (ref))))
#define VERIFY_REL(x, ref, rtol) VERIFY_NEAR(x, ref, (rtol)*std::fabs(ref))
