// Tests for core/run/run_checkpoint.h: a resume from a checkpoint ends with the bits of the run
// that was never stopped, the file round-trips every bit, and a torn, corrupt or foreign
// checkpoint is passed over for the previous one or for a full replay.
#include <QTemporaryDir>
#include <QtTest>
#include <cstring>
#include <fstream>
#include <string>

#include "core/project/plant_factory.h"
#include "core/project/project.h"
#include "core/run/experiment_engine.h"
#include "core/run/run_checkpoint.h"
#include "core/run/run_journal.h"

namespace {

bool sameBits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

bool sameLayers(const eq::MlpWeights& a, const eq::MlpWeights& b) {
  if (a.W.size() != b.W.size() || a.b.size() != b.b.size()) return false;
  for (std::size_t l = 0; l < a.W.size(); ++l) {
    if (a.W[l].rows() != b.W[l].rows() || a.W[l].cols() != b.W[l].cols() ||
        a.b[l].size() != b.b[l].size())
      return false;
    if (std::memcmp(a.W[l].data(), b.W[l].data(), sizeof(float) * a.W[l].size()) != 0) return false;
    if (std::memcmp(a.b[l].data(), b.b[l].data(), sizeof(float) * a.b[l].size()) != 0) return false;
  }
  return true;
}

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void writeAll(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

eq::Project smallProject(int samples, int every) {
  const char* file = "human-arm-fast.json";
  eq::Project p = eq::loadProject(std::string(EQ_PROJECTS_DIR "/") + file);
  p = eq::applyOverride(p, "babbling.samples=" + std::to_string(samples), file);
  p = eq::applyOverride(p, "evaluation.evaluate_every=" + std::to_string(every), file);
  return p;
}

/// A journalled run of 24 samples (grid every 8) with a checkpoint every 8 samples in `dir`.
struct Reference {
  eq::Dataset dataset;
  eq::MlpWeights weights;
  std::vector<eq::CurvePoint> curve;
  eq::BabblingTimings timings;
};
Reference runWithCheckpoints(const eq::Project& p, const QTemporaryDir& dir) {
  const std::unique_ptr<eq::Plant> plant = eq::makePlant(p);
  eq::ExperimentEngine engine(*plant, p);
  eq::JournalWriter journal(dir.filePath("journal.eqj").toStdString(), eq::journalSettings(p),
                            "ours");
  eq::CheckpointWriter checkpoints(dir.path().toStdString());
  engine.attachJournal(&journal);
  engine.attachCheckpoints(&checkpoints, 8);
  if (!engine.initialise()) return {};
  engine.runToEnd();
  checkpoints.wait();
  engine.attachJournal(nullptr);
  return {engine.babbler().dataset(), engine.babbler().model().weights(), engine.curve(),
          engine.babbler().timings()};
}

}  // namespace

class TestRunCheckpoint : public QObject {
  Q_OBJECT

 private slots:
  void aResumeFromACheckpointGivesTheSameBits() {
    const eq::Project p = smallProject(24, 8);
    QTemporaryDir dir;
    const Reference a = runWithCheckpoints(p, dir);
    QCOMPARE(static_cast<int>(a.dataset.samples.size()), 24);
    const std::string journal_path = dir.filePath("journal.eqj").toStdString();
    const eq::JournalContents whole = eq::readJournal(journal_path);
    // checkpoints at 8, 16, 24: the slots hold the last two (16 and 24)
    eq::CheckpointChoice choice = eq::findCheckpoint(dir.path().toStdString(), journal_path, whole);
    QVERIFY(choice.notes.empty());
    QVERIFY(choice.checkpoint);
    QCOMPARE(choice.checkpoint->samples, 24);
    QCOMPARE(choice.checkpoint->sequence, std::uint64_t(3));
    // the one before it, as a resume after a kill at sample 21 would find it (its slot is the
    // other one): 16 samples taken, 5 replayed, and the same bits at the end
    const eq::RunCheckpoint at16 = eq::decodeCheckpoint(
        QByteArray::fromStdString(readAll(eq::checkpointPath(dir.path().toStdString(), 0))),
        "checkpoint-0.eqc");
    QCOMPARE(at16.samples, 16);
    QCOMPARE(at16.curve_points, 2);
    eq::JournalContents cut = whole;
    cut.samples.resize(21);
    cut.curve.resize(2);
    const std::unique_ptr<eq::Plant> plant = eq::makePlant(p);
    eq::ExperimentEngine b(*plant, p);
    b.replay(cut);
    b.resumeFromCheckpoint(at16);
    QCOMPARE(b.resumedFromCheckpoint(), 16);
    QCOMPARE(b.pendingReplay(), 5);
    QCOMPARE(static_cast<int>(b.curve().size()), 2);
    b.runToEnd();
    QCOMPARE(b.pendingReplay(), 0);
    const eq::Dataset& db = b.babbler().dataset();
    QCOMPARE(db.samples.size(), a.dataset.samples.size());
    for (std::size_t i = 0; i < db.samples.size(); ++i) {
      QVERIFY2(sameBits(a.dataset.samples[i].u, db.samples[i].u), qPrintable(QString::number(i)));
      QVERIFY2(sameBits(a.dataset.samples[i].x, db.samples[i].x), qPrintable(QString::number(i)));
    }
    QVERIFY(sameLayers(a.weights, b.babbler().model().weights()));
    QCOMPARE(b.curve().size(), a.curve.size());
    for (std::size_t i = 0; i < a.curve.size(); ++i)
      QCOMPARE(b.curve()[i].grid.mean_error_mm, a.curve[i].grid.mean_error_mm);
    // the counters of the report add up as in the run never stopped
    QCOMPARE(b.babbler().timings().sample_epochs, a.timings.sample_epochs);
    QCOMPARE(b.babbler().timings().minibatch_steps, a.timings.minibatch_steps);
    QCOMPARE(b.babbler().timings().policy_solve_s.size(), a.timings.policy_solve_s.size());
  }

  void theFileRoundTripsEveryBit() {
    const eq::Project p = smallProject(24, 8);
    QTemporaryDir dir;
    runWithCheckpoints(p, dir);
    const std::string path = eq::checkpointPath(dir.path().toStdString(), 1);
    const QByteArray bytes = QByteArray::fromStdString(readAll(path));
    const eq::RunCheckpoint c = eq::decodeCheckpoint(bytes, "checkpoint-1.eqc");
    QCOMPARE(eq::encodeCheckpoint(c), bytes);  // same state, same bytes
    const eq::ForwardModel::TrainingState& m = c.babbler.model;
    QVERIFY(m.has_optimizer_state);
    QCOMPARE(m.optimizer, eq::OptimizerKind::Adam);  // the fast project trains with Adam
    QVERIFY(m.adam_steps > 0);
    QCOMPARE(m.first_moment.W.size(), m.weights.W.size());
    QCOMPARE(m.second_moment.W.front().rows(), m.weights.W.front().rows());
  }

  void aTornOrCorruptFileIsRefused() {
    const eq::Project p = smallProject(16, 8);
    QTemporaryDir dir;
    runWithCheckpoints(p, dir);
    const QByteArray bytes =
        QByteArray::fromStdString(readAll(eq::checkpointPath(dir.path().toStdString(), 0)));
    QVERIFY(bytes.size() > 100);
    // cut at every length: never read as a checkpoint
    for (int cut = 0; cut < bytes.size(); ++cut) {
      bool refused = false;
      try {
        eq::decodeCheckpoint(bytes.left(cut), "cut");
      } catch (const std::runtime_error&) {
        refused = true;
      }
      QVERIFY2(refused, qPrintable(QString("cut at %1 of %2 bytes").arg(cut).arg(bytes.size())));
    }
    // one flipped bit anywhere (a few positions in the header and the state)
    for (int at : {3, 20, bytes.indexOf('\n') + 5, int(bytes.size() / 2), int(bytes.size() - 1)}) {
      QByteArray bad = bytes;
      bad[at] = static_cast<char>(bad[at] ^ 0x10);
      QVERIFY_EXCEPTION_THROWN(eq::decodeCheckpoint(bad, "flipped"), std::runtime_error);
    }
  }

  void aDamagedNewestFallsBackToThePreviousOrToAFullReplay() {
    const eq::Project p = smallProject(16, 8);
    QTemporaryDir dir;
    runWithCheckpoints(p, dir);  // checkpoints at 8 (slot 1) and 16 (slot 0)
    const std::string d = dir.path().toStdString();
    const std::string journal_path = dir.filePath("journal.eqj").toStdString();
    const eq::JournalContents journal = eq::readJournal(journal_path);
    const std::string newest = eq::checkpointPath(d, 0);
    const std::string bytes = readAll(newest);
    writeAll(newest, bytes.substr(0, bytes.size() - 7));  // torn
    eq::CheckpointChoice choice = eq::findCheckpoint(d, journal_path, journal);
    QVERIFY(choice.checkpoint);
    QCOMPARE(choice.checkpoint->samples, 8);
    QCOMPARE(static_cast<int>(choice.notes.size()), 1);
    QVERIFY2(QString::fromStdString(choice.notes[0]).contains("torn"), choice.notes[0].c_str());
    // both damaged: none (the resume replays the whole journal)
    const std::string older = eq::checkpointPath(d, 1);
    std::string corrupt = readAll(older);
    corrupt[corrupt.size() / 2] ^= 0x01;
    writeAll(older, corrupt);
    choice = eq::findCheckpoint(d, journal_path, journal);
    QVERIFY(!choice.checkpoint);
    QCOMPARE(static_cast<int>(choice.notes.size()), 2);
    // a checkpoint of another journal (a new run in the same directory) is never taken
    writeAll(newest, bytes);
    std::string other = readAll(journal_path);
    other[0] = other[0] == '0' ? '1' : '0';  // another journal's bytes (here: its first CRC)
    writeAll(journal_path, other);
    choice = eq::findCheckpoint(d, journal_path, journal);
    QVERIFY(!choice.checkpoint);
    // removeCheckpoints clears the directory for a new run
    eq::removeCheckpoints(d);
    QVERIFY(!QFile::exists(QString::fromStdString(newest)));
    QVERIFY(!QFile::exists(QString::fromStdString(older)));
  }

  void aStateOfAnotherShapeIsRefusedAndLeavesTheBabblerAsItWas() {
    const eq::Project p = smallProject(8, 8);
    QTemporaryDir dir;
    runWithCheckpoints(p, dir);
    eq::RunCheckpoint c = eq::decodeCheckpoint(
        QByteArray::fromStdString(readAll(eq::checkpointPath(dir.path().toStdString(), 1))),
        "checkpoint-1.eqc");
    c.babbler.model.first_moment.W.front().resize(1, 1);
    const std::unique_ptr<eq::Plant> plant = eq::makePlant(p);
    eq::ExperimentEngine engine(*plant, p);
    engine.replay(eq::readJournal(dir.filePath("journal.eqj").toStdString()));
    QVERIFY_EXCEPTION_THROWN(engine.resumeFromCheckpoint(c), std::invalid_argument);
    QVERIFY(!engine.initialised());
    QCOMPARE(engine.resumedFromCheckpoint(), 0);
    QVERIFY(engine.initialise());  // the full replay still works
    QCOMPARE(engine.pendingReplay(), 7);
  }
};

QTEST_GUILESS_MAIN(TestRunCheckpoint)
#include "test_run_checkpoint.moc"
