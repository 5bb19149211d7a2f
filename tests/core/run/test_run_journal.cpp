// Tests for core/run/run_journal.h: record checksums, exact numbers, torn last records, settings
// differences.
#include <QTemporaryDir>
#include <QtTest>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include "core/run/run_journal.h"

namespace {

eq::Sample makeSample(int i) {
  eq::Sample s;
  s.u = Eigen::VectorXd::LinSpaced(6, 0.1 / (i + 1), 0.9 / (i + 3));
  s.u_policy = s.u * (1.0 / 3.0);
  s.x = Eigen::VectorXd(2);
  s.x << 0.4 + i * 1e-17, -std::nextafter(0.3, 1.0);
  s.x_ref = Eigen::VectorXd(2);
  s.x_ref << std::sqrt(2.0), std::numeric_limits<double>::denorm_min();
  s.usable = i % 3 != 0;
  s.noisy = i % 2 == 0;
  s.settle_time_s = 0.1 * i + 1.0 / 7.0;
  if (!s.usable) s.failure = "did not settle within 2 s";
  return s;
}

bool sameBits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeAll(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

QJsonObject settings() {
  const QJsonObject noise{{"sigma1", 0.1}};
  return {{"seed", 1}, {"babbling", QJsonObject{{"samples", 150}, {"noise", noise}}}};
}

}  // namespace

class TestRunJournal : public QObject {
  Q_OBJECT

 private slots:
  void crc32MatchesTheStandardCheckValue() {
    // the CRC-32/ISO-HDLC check value of "123456789" (every CRC catalogue lists it)
    QCOMPARE(eq::crc32("123456789", 9), std::uint32_t(0xCBF43926u));
    QCOMPARE(eq::crc32("", 0), std::uint32_t(0));
  }

  void samplesAndCurveRoundTripBitForBit() {
    QTemporaryDir dir;
    const std::string path = dir.filePath("journal.eqj").toStdString();
    eq::ReachSummary summary;
    summary.count = 36;
    summary.failed = 2;
    summary.mean_error_mm = 1.0 / 3.0;
    summary.sd_error_mm = std::sqrt(3.0);
    summary.max_error_mm = 7.25;
    summary.median_error_mm = 0.1;
    summary.mean_stimulation = 0.0739;
    summary.zero_component_count = 4;
    {
      eq::JournalWriter w(path, settings(), "ours");
      for (int i = 0; i < 5; ++i) w.appendSample(i, makeSample(i));
      w.appendCurvePoint(5, summary);
      QVERIFY(w.bytes() > 0);
    }
    const eq::JournalContents j = eq::readJournal(path);
    QCOMPARE(j.settings, settings());
    QCOMPARE(j.method, std::string("ours"));
    QCOMPARE(static_cast<int>(j.samples.size()), 5);
    QCOMPARE(j.dropped_bytes, std::int64_t(0));
    QCOMPARE(j.valid_bytes, static_cast<std::int64_t>(readAll(path).size()));
    QVERIFY(!j.finished);
    for (int i = 0; i < 5; ++i) {
      const eq::Sample a = makeSample(i), &b = j.samples[static_cast<std::size_t>(i)];
      QVERIFY(sameBits(a.u, b.u) && sameBits(a.u_policy, b.u_policy));
      QVERIFY(sameBits(a.x, b.x) && sameBits(a.x_ref, b.x_ref));
      QCOMPARE(a.usable, b.usable);
      QCOMPARE(a.noisy, b.noisy);
      QCOMPARE(a.failure, b.failure);
      QVERIFY(std::memcmp(&a.settle_time_s, &b.settle_time_s, sizeof(double)) == 0);
    }
    QCOMPARE(static_cast<int>(j.curve.size()), 1);
    QCOMPARE(j.curve[0].first, 5);
    const eq::ReachSummary& r = j.curve[0].second;
    QCOMPARE(r.count, 36);
    QCOMPARE(r.failed, 2);
    QCOMPARE(r.zero_component_count, 4);
    QVERIFY(r.mean_error_mm == summary.mean_error_mm && r.sd_error_mm == summary.sd_error_mm);
    QVERIFY(r.median_error_mm == summary.median_error_mm);
    QVERIFY(r.mean_stimulation == summary.mean_stimulation);
    {
      eq::JournalWriter w(path, j.valid_bytes);
      w.appendEnd();
    }
    QVERIFY(eq::readJournal(path).finished);
  }

  void tornLastRecordIsDroppedAtEveryByteOffset() {
    QTemporaryDir dir;
    const std::string path = dir.filePath("journal.eqj").toStdString();
    {
      eq::JournalWriter w(path, settings(), "ours");
      for (int i = 0; i < 3; ++i) w.appendSample(i, makeSample(i));
    }
    const std::string whole = readAll(path);
    const std::size_t last_start = whole.rfind('\n', whole.size() - 2) + 1;
    int checked = 0;
    // every cut inside the last record (including just its newline missing)
    for (std::size_t cut = last_start; cut < whole.size(); ++cut) {
      writeAll(path, whole.substr(0, cut));
      const eq::JournalContents j = eq::readJournal(path);
      QCOMPARE(static_cast<int>(j.samples.size()), 2);
      QCOMPARE(j.valid_bytes, static_cast<std::int64_t>(last_start));
      QCOMPARE(j.dropped_bytes, static_cast<std::int64_t>(cut - last_start));
      ++checked;
    }
    QVERIFY(checked > 100);
    // appending after a torn tail cuts it first: the journal is whole again
    writeAll(path, whole.substr(0, whole.size() - 5));
    {
      const eq::JournalContents j = eq::readJournal(path);
      eq::JournalWriter w(path, j.valid_bytes);
      w.appendSample(2, makeSample(2));
    }
    QCOMPARE(readAll(path), whole);
  }

  void flippedByteInTheLastRecordIsDetected() {
    QTemporaryDir dir;
    const std::string path = dir.filePath("journal.eqj").toStdString();
    {
      eq::JournalWriter w(path, settings(), "ours");
      for (int i = 0; i < 2; ++i) w.appendSample(i, makeSample(i));
    }
    std::string bytes = readAll(path);
    bytes[bytes.size() - 20] ^= 0x01;  // a digit of the last record: the checksum must fail
    writeAll(path, bytes);
    QCOMPARE(static_cast<int>(eq::readJournal(path).samples.size()), 1);
  }

  void damageBeforeTheLastRecordIsAnError() {
    QTemporaryDir dir;
    const std::string path = dir.filePath("journal.eqj").toStdString();
    {
      eq::JournalWriter w(path, settings(), "ours");
      for (int i = 0; i < 3; ++i) w.appendSample(i, makeSample(i));
    }
    std::string bytes = readAll(path);
    const std::size_t second = bytes.find('\n', bytes.find('\n') + 1) + 1;  // sample 1
    bytes[second + 30] ^= 0x01;
    writeAll(path, bytes);
    QVERIFY_EXCEPTION_THROWN(eq::readJournal(path), std::runtime_error);
  }

  void notAJournalIsRefused() {
    QTemporaryDir dir;
    const std::string path = dir.filePath("other.eqj").toStdString();
    writeAll(path, "{\"format\": \"equilibria-project\"}\n");
    QVERIFY_EXCEPTION_THROWN(eq::readJournal(path), std::runtime_error);
    // empty, or a torn header: nothing recorded (a kill right at the start), not an error
    writeAll(path, "");
    QVERIFY(!eq::readJournal(path).has_header);
    writeAll(path, "12345678 {\"type\":\"hea");  // no newline yet: a torn first write
    QVERIFY(!eq::readJournal(path).has_header);
  }

  void settingsDifferencesNameTheKeys() {
    QJsonObject now = settings();
    QVERIFY(eq::settingsDifferences(settings(), now).empty());
    QJsonObject babbling = now.value("babbling").toObject();
    babbling.insert("samples", 300);
    now.insert("babbling", babbling);
    now.insert("extra", true);
    const std::vector<std::string> d = eq::settingsDifferences(settings(), now);
    QCOMPARE(static_cast<int>(d.size()), 2);
    QVERIFY(d[0].find("babbling.samples: 150 in the journal, 300 now") != std::string::npos ||
            d[1].find("babbling.samples: 150 in the journal, 300 now") != std::string::npos);
  }
};

QTEST_GUILESS_MAIN(TestRunJournal)
#include "test_run_journal.moc"
