// Tests for core/plant/remote_plant.{h,cpp}, robot_server.{h,cpp} and robot_protocol.{h,cpp}:
// loopback runs against an in-process RobotServer give exactly the in-process results; client
// safety (clamp, rate limit, zero on exit, emergency stop) and server safety (watchdog, limits);
// and every failure (refused, stalled, killed, garbled, out of range) becomes a clear fault.
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QtTest>
#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include "core/learn/babbler.h"
#include "core/plant/pneumatic_arm_plant.h"
#include "core/plant/remote_plant.h"
#include "core/plant/robot_server.h"
#include "core/plant/settle.h"
#include "core/project/plant_factory.h"
#include "core/project/project.h"
#include "tests/support/robot_server_thread.h"

using namespace eq;

namespace {

Eigen::VectorXd u0() {
  Eigen::VectorXd u(5);
  u << 0.2, 0.4, 0.2, 0.2, 0.2;
  return u;
}

// a RobotServer on its own thread, serving its own pneumatic arm, on a free port
class ServerThread : public eq_test::RobotServerThread {
 public:
  explicit ServerThread(RobotServerOptions options = {}, PneumaticArmParams params = {})
      : RobotServerThread(std::make_unique<PneumaticArmPlant>(params), options) {}
  RobotConnection connection() const {
    RobotConnection c;
    c.port = port();
    c.connect_timeout_s = 2.0;
    c.reply_timeout_s = 2.0;
    c.max_rate_per_s = 0.0;
    return c;
  }
};

RobotServerOptions withFault(RobotFault::Kind kind, int at) {
  RobotServerOptions o;
  o.fault.kind = kind;
  o.fault.at_request = at;
  return o;
}

Project fastRobot() { return loadProject(EQ_PROJECTS_DIR "/pneumatic-robot-fast.json"); }

// raw JSON lines, so that tests can also send what the codec would never encode
std::string jsonLine(const QJsonObject& o) {
  return QJsonDocument(o).toJson(QJsonDocument::Compact).toStdString();
}
QJsonObject parseLine(const std::string& line) {
  return QJsonDocument::fromJson(QByteArray::fromStdString(line)).object();
}

// one status request on a fresh connection
QJsonObject status(int port) {
  std::string error, line;
  LineSocket s = LineSocket::connectTo("127.0.0.1", port, 1.0, &error);
  s.writeLine(jsonLine({{"cmd", "hello"}, {"version", 1}}), deadlineIn(1.0));
  s.readLine(&line, deadlineIn(1.0));
  s.writeLine(jsonLine({{"cmd", "status"}}), deadlineIn(1.0));
  s.readLine(&line, deadlineIn(1.0));
  return parseLine(line);
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

class TestRemotePlant : public QObject {
  Q_OBJECT
 private slots:
  void helloDescribesTheServedPlant() {
    ServerThread server;
    RemotePlant robot(server.connection());
    const PlantInfo info = robot.info();
    QCOMPARE(info.kind, std::string("remote"));
    QCOMPARE(robot.servedKind(), std::string("pneumatic_arm"));
    QCOMPARE(info.control_names, std::vector<std::string>({"SR", "SA", "EE", "EF", "BI"}));
    QCOMPARE(info.observation_names, std::vector<std::string>({"hand_x_m", "hand_y_m"}));
    QCOMPARE(info.antagonist_pairs, (std::vector<std::pair<int, int>>{{0, 1}, {2, 3}}));
    QCOMPARE(info.unpaired_controls, std::vector<int>({4}));
    QVERIFY(!info.has_exact_state);
    QVERIFY(!info.is_deterministic);  // the simulated sensor is noisy
  }

  void settleOverTheWireEqualsInProcessBitForBit() {
    // the same seed gives the same sensor noise: the protocol adds nothing
    ServerThread server;
    RemotePlant robot(server.connection());
    PneumaticArmPlant local;
    SettleOptions o;
    o.hold_time_s = 0.3;
    o.timeout_s = 6.0;
    o.sample_interval_s = 0.005;
    o.polish_static = false;
    robot.reset(42);
    local.reset(42);
    const Equilibrium a = settle(robot, u0(), o), b = settle(local, u0(), o);
    QVERIFY(a.usable() && b.usable());
    QCOMPARE(a.time_s, b.time_s);
    QCOMPARE(a.x, b.x);
    QCOMPARE(robot.time_s(), local.time_s());
    // the generic settle with settleReady (pressures in band) matches the spec's u0 (spec §14.4)
    QVERIFY(std::abs(local.state().q_rad[0] * 180 / M_PI - 38.10) < 0.1);
    QVERIFY(std::abs(local.state().q_rad[1] * 180 / M_PI - 76.73) < 0.1);
  }

  void babblingAgainstTheServerGivesTheInProcessDataset() {
    Project p = fastRobot();
    p.babbling.samples = 20;
    auto babble = [&](Plant& plant, Dataset* d, MlpWeights* w) {
      Babbler b(plant, p.babbling);
      QVERIFY(b.initialise());
      b.run(100);
      *d = b.dataset();
      *w = b.model().weights();
    };
    Dataset local_data, remote_data;
    MlpWeights local_w, remote_w;
    {
      PneumaticArmPlant local(p.pneumatic_arm);
      babble(local, &local_data, &local_w);
    }
    {
      ServerThread server({}, p.pneumatic_arm);
      RobotConnection c = server.connection();
      c.expected_controls = projectControlNames(p);
      RemotePlant robot(c);
      babble(robot, &remote_data, &remote_w);
    }
    QCOMPARE(remote_data.samples.size(), size_t(20));
    QCOMPARE(remote_data.samples.size(), local_data.samples.size());
    for (size_t i = 0; i < local_data.samples.size(); ++i) {
      QCOMPARE(remote_data.samples[i].u, local_data.samples[i].u);
      QCOMPARE(remote_data.samples[i].x, local_data.samples[i].x);
      QCOMPARE(remote_data.samples[i].settle_time_s, local_data.samples[i].settle_time_s);
      QCOMPARE(remote_data.samples[i].noisy, local_data.samples[i].noisy);
    }
    for (size_t l = 0; l < local_w.W.size(); ++l) QCOMPARE(remote_w.W[l], local_w.W[l]);
  }

  void projectMustMatchTheAnnouncedControls() {
    ServerThread server;
    RobotConnection c = server.connection();
    c.expected_controls = {"EF", "EE", "BiF", "BiE", "SF", "SE"};
    try {
      RemotePlant robot(c);
      QFAIL("a robot with other controls was accepted");
    } catch (const std::runtime_error& e) {
      QVERIFY2(QString(e.what()).contains("announces controls (SR,SA,EE,EF,BI)"), e.what());
    }
  }

  void stimulationIsClampedAndRateLimited() {
    ServerThread server;
    RobotConnection c = server.connection();
    c.max_rate_per_s = 10.0;
    RemotePlant robot(c);
    robot.reset(1);
    Eigen::VectorXd u = Eigen::VectorXd::Constant(5, 1.7);
    u[0] = -0.5;
    // 30 ms at 10 per second: at most 0.3 up from 0, and never outside [0, 1]
    QVERIFY(robot.advance(u, 0.03).ok());
    QVERIFY(robot.setPoint().maxCoeff() <= 0.3 + 1e-12);
    QVERIFY(robot.setPoint().minCoeff() >= 0.0);
    QVERIFY(std::abs(robot.time_s() - 0.03) < 1e-9);
    // after long enough the target (clamped to 1 and 0) is reached and held
    QVERIFY(robot.advance(u, 0.2).ok());
    Eigen::VectorXd expected = Eigen::VectorXd::Ones(5);
    expected[0] = 0.0;
    QCOMPARE(robot.setPoint(), expected);
    QCOMPARE(status(server.port()).value("u").toArray().at(1).toDouble(), 1.0);
  }

  void destructionLeavesTheRobotUnstimulated() {
    ServerThread server;
    {
      RemotePlant robot(server.connection());
      robot.reset(1);
      QVERIFY(robot.advance(u0(), 0.05).ok());
      QCOMPARE(status(server.port()).value("u").toArray().at(1).toDouble(), 0.4);
    }
    QCOMPARE(status(server.port()).value("u").toArray().at(1).toDouble(), 0.0);
  }

  void refusedConnectionThrowsNamingTheRobot() {
    ServerThread server;
    RobotConnection c = server.connection();
    server.shutdown();  // nobody listens on the port any more
    try {
      RemotePlant robot(c);
      QFAIL("connected to nothing");
    } catch (const std::runtime_error& e) {
      QVERIFY2(
          QString(e.what()).contains("127.0.0.1:" + QString::number(c.port) + ": cannot connect"),
          e.what());
    }
  }

  void stalledServerTimesOutAtHello() {
    // a listener that accepts (in the kernel) but never answers
    ListenSocket silent;
    silent.listenOn("127.0.0.1", 0);
    RobotConnection c;
    c.port = silent.port();
    c.connect_timeout_s = 0.3;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      RemotePlant robot(c);
      QFAIL("a silent server was accepted");
    } catch (const std::runtime_error& e) {
      QVERIFY2(QString(e.what()).contains("no reply to 'hello' within 0.3 s"), e.what());
    }
    QVERIFY(secondsSince(t0) < 2.0);
  }

  void failuresMidSettleBecomeFaults_data() {
    QTest::addColumn<int>("kind");
    QTest::addColumn<QString>("message");
    QTest::addColumn<int>("status");
    QTest::newRow("killed") << int(RobotFault::Kind::Die) << "connection lost during 'set'"
                            << int(StepStatus::Disconnected);
    QTest::newRow("stalled") << int(RobotFault::Kind::Stall) << "no reply to 'set' within 0.5"
                             << int(StepStatus::Disconnected);
    QTest::newRow("garbled") << int(RobotFault::Kind::Garble) << "malformed reply to 'set'"
                             << int(StepStatus::Disconnected);
  }
  void failuresMidSettleBecomeFaults() {
    QFETCH(int, kind);
    QFETCH(QString, message);
    QFETCH(int, status);
    ServerThread server(withFault(static_cast<RobotFault::Kind>(kind), 50));
    RobotConnection c = server.connection();
    c.reply_timeout_s = 0.5;
    RemotePlant robot(c);
    robot.reset(1);
    SettleOptions o;
    o.hold_time_s = 0.3;
    o.sample_interval_s = 0.005;
    const auto t0 = std::chrono::steady_clock::now();
    const Equilibrium e = settle(robot, u0(), o);
    QVERIFY(secondsSince(t0) < 3.0);
    QVERIFY(!e.usable());
    QCOMPARE(int(e.step.status), status);
    QVERIFY2(QString::fromStdString(e.step.message).contains(message), e.step.message.c_str());
    QVERIFY2(QString::fromStdString(e.step.message).contains("robot 127.0.0.1:"),
             e.step.message.c_str());
    // latched: later calls fail at once and observe() keeps the last good reading
    QCOMPARE(int(robot.fault().status), status);
    QCOMPARE(int(robot.advance(u0(), 0.01).status), status);
    QVERIFY(robot.observe().allFinite());
  }

  void outOfRangeReadingBecomesAFault() {
    ServerThread server(withFault(RobotFault::Kind::OutOfRange, 10));
    RemotePlant robot(server.connection());
    robot.reset(1);
    SettleOptions o;
    o.sample_interval_s = 0.005;
    const Equilibrium e = settle(robot, u0(), o);
    QVERIFY(!e.usable());
    QCOMPARE(e.step.status, StepStatus::Disconnected);
    QVERIFY2(QString::fromStdString(e.step.message)
                 .contains("reply to 'read' out of range: hand_x_m = 1000 is outside [-2, 2]"),
             e.step.message.c_str());
    QVERIFY(std::abs(e.x[0]) < 2.0);  // never the bad value
  }

  void babblingStopsCleanlyWhenTheRobotIsLost() {
    Project p = fastRobot();
    p.babbling.samples = 30;
    // about 280 sets per reach at 5 ms: the server dies during the 4th or 5th sample
    ServerThread server(withFault(RobotFault::Kind::Die, 1200), p.pneumatic_arm);
    RemotePlant robot(server.connection());
    Babbler b(robot, p.babbling);
    QVERIFY(b.initialise());
    StepReport last;
    const int steps = b.run(100, [&](const StepReport& r) {
      last = r;
      return true;
    });
    QVERIFY(last.fatal);
    QVERIFY2(QString::fromStdString(last.failure).startsWith("disconnected: robot 127.0.0.1:"),
             last.failure.c_str());
    QVERIFY(steps >= 2 && steps < 10);
    // only real measurements were stored
    QCOMPARE(int(b.dataset().samples.size()), steps);
    for (const Sample& s : b.dataset().samples) QVERIFY(s.usable && s.x.allFinite());
  }

  void watchdogZeroesAStalledLearnersStimulation() {
    RobotServerOptions o;
    ServerThread server(o);
    RobotConnection c = server.connection();
    c.watchdog_s = 0.1;
    RemotePlant robot(c);
    robot.reset(1);
    QVERIFY(robot.advance(u0(), 0.01).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(400));  // the learner "stalls"
    const QJsonObject st = status(server.port());
    QVERIFY(st.value("watchdog_tripped").toBool());
    QCOMPARE(st.value("u").toArray().at(1).toDouble(), 0.0);
    const StepResult r = robot.advance(u0(), 0.01);
    QCOMPARE(r.status, StepStatus::Stopped);
    QVERIFY2(QString::fromStdString(r.message).contains("watchdog"), r.message.c_str());
  }

  void watchdogTripBetweenReachesIsClearedByReset() {
    ServerThread server;
    RobotConnection c = server.connection();
    c.watchdog_s = 0.1;
    RemotePlant robot(c);
    robot.reset(1);
    QVERIFY(robot.advance(u0(), 0.01).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // training between samples
    robot.reset(2);                                               // the next reach from rest
    QVERIFY(robot.advance(u0(), 0.01).ok());
  }

  void emergencyStopFromAnotherThreadStopsTheLearner() {
    ServerThread server;
    RemotePlant robot(server.connection());
    robot.reset(1);
    QVERIFY(robot.advance(u0(), 0.01).ok());
    std::string ack;
    std::thread gui([&] { ack = robot.emergencyStop(); });
    gui.join();
    QVERIFY2(QString::fromStdString(ack).contains("stopped"), ack.c_str());
    QCOMPARE(status(server.port()).value("u").toArray().at(1).toDouble(), 0.0);
    const StepResult r = robot.advance(u0(), 0.01);
    QCOMPARE(r.status, StepStatus::Stopped);
    QVERIFY2(QString::fromStdString(r.message).contains("emergency stop"), r.message.c_str());
  }

  void emergencyStopLatchesForOpenSessionsOnly() {
    ServerThread server;
    RemotePlant first(server.connection());
    first.reset(1);
    QVERIFY(first.advance(u0(), 0.01).ok());
    RobotConnection c = server.connection();
    QVERIFY(QString::fromStdString(sendEmergencyStop(c)).contains("stopped"));
    // the open session is refused ...
    const StepResult r = first.advance(u0(), 0.01);
    QCOMPARE(r.status, StepStatus::Stopped);
    QVERIFY2(QString::fromStdString(r.message).contains("refused 'set': stopped"),
             r.message.c_str());
  }

  void newSessionAfterEmergencyStopMayRunAgain() {
    ServerThread server;
    {
      RemotePlant first(server.connection());
      first.reset(1);
      sendEmergencyStop(server.connection());
    }
    RemotePlant second(server.connection());
    second.reset(1);
    QVERIFY(second.fault().ok());
    QVERIFY(second.advance(u0(), 0.01).ok());
  }

  void serverRefusesOutOfRangeRequests() {
    ServerThread server;
    std::string error, line;
    LineSocket s = LineSocket::connectTo("127.0.0.1", server.port(), 1.0, &error);
    auto ask = [&](const QJsonObject& m) {
      s.writeLine(jsonLine(m), deadlineIn(1.0));
      s.readLine(&line, deadlineIn(1.0));
      return parseLine(line);
    };
    QCOMPARE(ask({{"cmd", "status"}}).value("error").toString(), QString("bad_request"));
    QCOMPARE(ask({{"cmd", "hello"}, {"version", 2}}).value("error").toString(), QString("version"));
    QVERIFY(ask({{"cmd", "hello"}, {"version", 1}}).value("ok").toBool());
    QJsonObject r = ask({{"cmd", "set"}, {"u", QJsonArray{0, 0, 1.5, 0, 0}}, {"hold_s", 0.01}});
    QCOMPARE(r.value("error").toString(), QString("out_of_range"));
    QVERIFY2(r.value("message").toString().contains("u[2] (EE) = 1.5 is outside [0, 1]"),
             qPrintable(r.value("message").toString()));
    r = ask({{"cmd", "set"}, {"u", QJsonArray{0, 0, 0, 0, 0}}, {"hold_s", -1}});
    QCOMPARE(r.value("error").toString(), QString("out_of_range"));
    QCOMPARE(ask({{"cmd", "fly"}, {"id", 9}}).value("id").toInt(), 9);
    s.writeLine("not json", deadlineIn(1.0));
    s.readLine(&line, deadlineIn(1.0));
    QVERIFY2(QString::fromStdString(line).contains("\"malformed\""), line.c_str());
  }

  void robotAddressesParse() {
    const RobotConnection c = parseRobotAddress("robot.local:7000");
    QCOMPARE(c.host, std::string("robot.local"));
    QCOMPARE(c.port, 7000);
    QCOMPARE(parseRobotAddress("[::1]:80").host, std::string("::1"));
    for (const char* bad : {"7000", "host:", ":7000", "host:0", "host:70000", "host:7a"}) {
      bool thrown = false;
      try {
        parseRobotAddress(bad);
      } catch (const std::invalid_argument&) {
        thrown = true;
      }
      QVERIFY2(thrown, bad);
    }
    QCOMPARE(parseRobotFault("garble@12").at_request, 12);
    QVERIFY_EXCEPTION_THROWN(parseRobotFault("explode@1"), std::invalid_argument);
    QVERIFY_EXCEPTION_THROWN(parseRobotFault("stall@0"), std::invalid_argument);
  }
};

QTEST_GUILESS_MAIN(TestRemotePlant)
#include "test_remote_plant.moc"
