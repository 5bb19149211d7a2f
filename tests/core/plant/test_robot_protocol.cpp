// Tests for core/plant/robot_protocol.{h,cpp} and robot_socket.{h,cpp}: every message survives
// its codec's round trip exactly; requests that break a rule of docs/robot-protocol.md are
// refused with the documented code; the line limit holds on a real loopback socket.
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QtTest>
#include <set>
#include <sys/socket.h>
#include <thread>

#include "core/plant/robot_protocol.h"
#include "core/plant/robot_socket.h"

using namespace eq;

namespace {

Eigen::VectorXd vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values) v[i++] = x;
  return v;
}

// values whose shortest decimal form is long: a lossy codec would change them
const double kThird = 1.0 / 3.0;
const double kTenth = 0.1 + 0.2;

RobotRequest roundTripRequest(const RobotRequest& request, const QJsonValue& id) {
  RobotRequest back;
  QJsonValue back_id;
  RobotRefusal refusal;
  const std::string line = encodeRobotRequest(request, id);
  if (!decodeRobotRequest(line, &back, &back_id, &refusal))
    qFatal("request refused: %s (%s)", refusal.message.c_str(), line.c_str());
  if (back_id != id) qFatal("id not kept: %s", line.c_str());
  return back;
}

RobotReply roundTripReply(const RobotReply& reply, const RobotRequest& request) {
  RobotReply back;
  QJsonValue id;
  std::string error;
  const std::string line = encodeRobotReply(reply, 7);
  if (!decodeRobotReply(line, request, &back, &id, &error))
    qFatal("reply not decoded: %s (%s)", error.c_str(), line.c_str());
  if (id != QJsonValue(7)) qFatal("id not kept: %s", line.c_str());
  return back;
}

// decodes a raw request line that must be refused; returns the refusal
RobotRefusal refusalOf(const std::string& line, QJsonValue* id = nullptr) {
  RobotRequest request;
  QJsonValue echoed;
  RobotRefusal refusal;
  if (decodeRobotRequest(line, &request, &echoed, &refusal))
    qFatal("accepted a bad request: %s", line.c_str());
  if (id) *id = echoed;
  return refusal;
}

bool accepted(const std::string& line, RobotRequest* request = nullptr) {
  RobotRequest r;
  QJsonValue id;
  RobotRefusal refusal;
  const bool ok = decodeRobotRequest(line, &r, &id, &refusal);
  if (request) *request = r;
  return ok;
}

}  // namespace

class TestRobotProtocol : public QObject {
  Q_OBJECT
 private slots:
  // ---- one round trip per message ----
  void helloRoundTrips() {
    RobotHello h;
    h.client = "lab bridge 2.0";
    h.watchdog_s = kThird;
    QVERIFY(std::get<RobotHello>(roundTripRequest(h, 1)) == h);
    RobotHello bare;  // no client, no watchdog: both stay "not sent"
    QVERIFY(std::get<RobotHello>(roundTripRequest(bare, {})) == bare);
    QVERIFY(!QString::fromStdString(encodeRobotRequest(bare)).contains("watchdog_s"));
  }
  void resetRoundTripsEvery64BitSeed() {
    for (std::uint64_t seed :
         {std::uint64_t(0), std::uint64_t(1), std::uint64_t(1) << 53, ~std::uint64_t(0)}) {
      const RobotReset r{seed};
      QVERIFY(std::get<RobotReset>(roundTripRequest(r, QString("a"))) == r);
    }
  }
  void setRoundTripsExactly() {
    const RobotSet s{vec({0.0, kThird, kTenth, 1.0, 5e-324}), 0.005};
    QVERIFY(std::get<RobotSet>(roundTripRequest(s, 3)) == s);
  }
  void bareCommandsRoundTrip() {
    QVERIFY(std::holds_alternative<RobotRead>(roundTripRequest(RobotRead{}, 4)));
    QVERIFY(std::holds_alternative<RobotStatus>(roundTripRequest(RobotStatus{}, 5)));
    QVERIFY(std::holds_alternative<RobotStop>(roundTripRequest(RobotStop{}, 6)));
  }
  void helloReplyRoundTrips() {
    RobotHelloReply h;
    h.server = "equilibria robot-server 0.1.0";
    h.plant = "pneumatic_arm";
    h.controls = {{"SR", 0, 1}, {"SA", 0, 1}, {"EE", 0, kThird}};
    h.observations = {{"hand_x_m", -2, 2}, {"hand_y_m", -kTenth, 2}};
    h.antagonist_pairs = {{0, 1}};
    h.unpaired = {2};
    h.deterministic = true;
    h.clock = "real";
    h.watchdog_s = 0.25;
    h.max_hold_s = 10;
    QVERIFY(std::get<RobotHelloReply>(roundTripReply(h, RobotHello{})) == h);
  }
  void resetReplyRoundTrips() {
    const RobotResetReply r{kThird};
    QVERIFY(std::get<RobotResetReply>(roundTripReply(r, RobotReset{})) == r);
  }
  void setReplyRoundTripsWithAndWithoutJointAngles() {
    RobotSetReply r{0.005, kTenth, false, vec({0.174, kThird})};
    QVERIFY(std::get<RobotSetReply>(roundTripReply(r, RobotSet{})) == r);
    r.q_rad.resize(0);
    QVERIFY(std::get<RobotSetReply>(roundTripReply(r, RobotSet{})) == r);
  }
  void readReplyRoundTrips() {
    const RobotReadReply r{1.345, vec({0.4574, -kThird})};
    QVERIFY(std::get<RobotReadReply>(roundTripReply(r, RobotRead{})) == r);
  }
  void statusReplyRoundTrips() {
    const RobotStatusReply r{1.345, vec({0.2, 0.4}), 0.0, true, false, true, true, kThird};
    QVERIFY(std::get<RobotStatusReply>(roundTripReply(r, RobotStatus{})) == r);
  }
  void stopReplyRoundTrips() {
    QVERIFY(std::get<RobotStopReply>(roundTripReply(RobotStopReply{true}, RobotStop{})) ==
            RobotStopReply{true});
  }
  void everyRefusalRoundTrips() {
    for (const RobotErrorInfo& e : robotErrors()) {
      const RobotRefusal r{e.error, std::string("because ") + e.code};
      QVERIFY2(std::get<RobotRefusal>(roundTripReply(r, RobotSet{})) == r, e.code);
    }
  }

  // ---- the one list of codes ----
  void errorCodesAreUniqueAndParse() {
    std::set<std::string> codes;
    for (const RobotErrorInfo& e : robotErrors()) {
      QVERIFY2(codes.insert(e.code).second, e.code);
      RobotError parsed{};
      QVERIFY(parseRobotError(e.code, &parsed));
      QCOMPARE(int(parsed), int(e.error));
      QCOMPARE(std::string(robotErrorCode(e.error)), std::string(e.code));
    }
    QCOMPARE(int(codes.size()), 10);
    RobotError parsed{};
    QVERIFY(!parseRobotError("exploded", &parsed));
  }

  // ---- requests that break a rule ----
  void refusals_data() {
    QTest::addColumn<QString>("line");
    QTest::addColumn<QString>("code");
    QTest::addColumn<QString>("message");
    QTest::newRow("not JSON") << "not json"
                              << "malformed"
                              << "malformed JSON at byte";
    QTest::newRow("not an object") << "[1, 2]"
                                   << "malformed"
                                   << "not a JSON object";
    QTest::newRow("two cmd keys") << R"({"cmd": "read", "cmd": "stop", "id": 1})"
                                  << "bad_request"
                                  << "duplicate key 'cmd'";
    QTest::newRow("nested duplicate") << R"({"cmd": "read", "x": {"a": 1, "a": 2}})"
                                      << "bad_request"
                                      << "duplicate key 'x.a'";
    QTest::newRow("no cmd") << R"({"id": 1})"
                            << "unknown_command"
                            << "'cmd' missing";
    QTest::newRow("cmd not a string") << R"({"cmd": 3})"
                                      << "unknown_command"
                                      << "'cmd' missing";
    QTest::newRow("unknown cmd") << R"({"cmd": "fly"})"
                                 << "unknown_command"
                                 << "unknown command 'fly' (known: hello, reset, set, read, "
                                    "status, stop)";
    QTest::newRow("set without hold_s") << R"({"cmd": "set", "u": [0, 0, 0, 0, 0]})"
                                        << "bad_request"
                                        << "set: missing 'hold_s' (a number)";
    QTest::newRow("hold_s a string") << R"({"cmd": "set", "u": [0, 0, 0, 0, 0], "hold_s": "0.01"})"
                                     << "bad_request"
                                     << "set: 'hold_s' must be a number";
    QTest::newRow("set without u") << R"({"cmd": "set", "hold_s": 0})"
                                   << "bad_request"
                                   << "set: missing 'u' (an array of numbers)";
    QTest::newRow("u entry a string") << R"({"cmd": "set", "u": [0, "0", 0], "hold_s": 0})"
                                      << "bad_request"
                                      << "set: 'u[1]' must be a number";
    QTest::newRow("unknown field") << R"({"cmd": "set", "u": [0], "hold_s": 0, "hold": 1})"
                                   << "bad_request"
                                   << "set: unknown field 'hold'";
    QTest::newRow("field on a bare command") << R"({"cmd": "read", "fast": true})"
                                             << "bad_request"
                                             << "read: unknown field 'fast'";
    QTest::newRow("hello without version") << R"({"cmd": "hello"})"
                                           << "bad_request"
                                           << "hello: missing 'version' (an integer)";
    QTest::newRow("fractional version") << R"({"cmd": "hello", "version": 1.5})"
                                        << "bad_request"
                                        << "hello: 'version' must be an integer";
    QTest::newRow("watchdog a string") << R"({"cmd": "hello", "version": 1, "watchdog_s": "1"})"
                                       << "bad_request"
                                       << "hello: 'watchdog_s' must be a number";
    QTest::newRow("seed 2^53") << R"({"cmd": "reset", "seed": 9007199254740992})"
                               << "bad_request"
                               << "below 2^53";
    QTest::newRow("seed fractional") << R"({"cmd": "reset", "seed": 1.5})"
                                     << "bad_request"
                                     << "below 2^53";
    QTest::newRow("seed negative") << R"({"cmd": "reset", "seed": -1})"
                                   << "bad_request"
                                   << "below 2^53";
    QTest::newRow("seed 2^64 as text") << R"({"cmd": "reset", "seed": "18446744073709551616"})"
                                       << "bad_request"
                                       << "decimal string (64-bit)";
    QTest::newRow("seed with a sign") << R"({"cmd": "reset", "seed": "+1"})"
                                      << "bad_request"
                                      << "decimal string";
  }
  void refusals() {
    QFETCH(QString, line);
    QFETCH(QString, code);
    QFETCH(QString, message);
    const RobotRefusal r = refusalOf(line.toStdString());
    QCOMPARE(QString(robotErrorCode(r.error)), code);
    QVERIFY2(QString::fromStdString(r.message).contains(message), r.message.c_str());
  }

  void seedLimitsAreExact() {
    RobotRequest r;
    QVERIFY(accepted(R"({"cmd": "reset", "seed": 9007199254740991})", &r));
    QCOMPARE(std::get<RobotReset>(r).seed, std::uint64_t(9007199254740991ULL));
    QVERIFY(accepted(R"({"cmd": "reset", "seed": "18446744073709551615"})", &r));
    QCOMPARE(std::get<RobotReset>(r).seed, ~std::uint64_t(0));
    QVERIFY(accepted(R"({"cmd": "reset"})", &r));  // no seed: 1
    QCOMPARE(std::get<RobotReset>(r).seed, std::uint64_t(1));
  }

  void idsAreEchoedAsAnyValueButNotFromMalformedLines() {
    QJsonValue id;
    refusalOf(R"({"cmd": "fly", "id": {"run": [1, "a"]}})", &id);
    QCOMPARE(id, QJsonValue(QJsonObject{{"run", QJsonArray{1, "a"}}}));
    refusalOf(R"({"cmd": "fly", "id": 1)", &id);  // not JSON: no id
    QVERIFY(id.isUndefined());
    refusalOf(R"({"cmd": "read", "id": 1, "id": 2})", &id);  // which one? neither
    QVERIFY(id.isUndefined());
    refusalOf(R"({"cmd": "read", "cmd": "stop", "id": 4})", &id);
    QCOMPARE(id, QJsonValue(4));
  }

  void replyDecodingNamesWhatIsWrong() {
    RobotReply reply;
    QJsonValue id;
    std::string error;
    QVERIFY(!decodeRobotReply(R"({"id": 1, "t": 0})", RobotSet{}, &reply, &id, &error));
    QCOMPARE(error, std::string("no 'ok' flag"));
    QVERIFY(
        !decodeRobotReply(R"({"ok": true, "t": 0, "speed": 0})", RobotSet{}, &reply, &id, &error));
    QCOMPARE(error, std::string("no 'ready' flag"));
    QVERIFY(
        !decodeRobotReply(R"({"ok": true, "t": "0", "x": [1]})", RobotRead{}, &reply, &id, &error));
    QCOMPARE(error, std::string("'t' is not a finite number"));
    QVERIFY(!decodeRobotReply(R"({"ok": false, "error": "exploded"})", RobotRead{}, &reply, &id,
                              &error));
    QVERIFY(!decodeRobotReply(R"({"ok": true, "version": 1, "controls": [],
        "observations": [{"name": "x", "min": 0, "max": 1}]})",
                              RobotHello{}, &reply, &id, &error));
    QVERIFY2(QString::fromStdString(error).contains("'controls' must list"), error.c_str());
    // a bridge may add fields of its own
    QVERIFY(decodeRobotReply(R"({"ok": true, "t": 0, "speed": 0, "ready": true, "temp_C": 31})",
                             RobotSet{}, &reply, &id, &error));
  }

  // ---- the transport's line limit, on a real loopback connection ----
  void lineLimitHoldsForCompleteAndUnfinishedLines() {
    ListenSocket listener;
    listener.listenOn("127.0.0.1", 0);
    std::string error;
    LineSocket client = LineSocket::connectTo("127.0.0.1", listener.port(), 2.0, &error);
    QVERIFY2(client.valid(), error.c_str());
    LineSocket server;
    for (int i = 0; i < 200 && !server.valid(); ++i) {
      server = listener.acceptOne();
      if (!server.valid()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    QVERIFY(server.valid());
    const std::string at_limit(kRobotMaxLineBytes, 'a');
    std::thread writer([&] {
      client.writeLine(at_limit, deadlineIn(10.0));        // accepted
      client.writeLine(at_limit + "b", deadlineIn(10.0));  // one byte too long
    });
    std::string line;
    QCOMPARE(server.readLine(&line, deadlineIn(10.0), &error), IoStatus::Ok);
    QCOMPARE(line.size(), kRobotMaxLineBytes);
    QCOMPARE(server.readLine(&line, deadlineIn(10.0), &error), IoStatus::TooLong);
    writer.join();
    // an endless line is refused after the limit, with the buffer bounded by the limit + a chunk
    LineSocket client2 = LineSocket::connectTo("127.0.0.1", listener.port(), 2.0, &error);
    LineSocket server2;
    for (int i = 0; i < 200 && !server2.valid(); ++i) {
      server2 = listener.acceptOne();
      if (!server2.valid()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    std::atomic<bool> done{false};
    std::thread streamer([&] {
      const std::string chunk(65536, 'x');  // never a newline
      while (!done) {
        if (::send(client2.fd(), chunk.data(), chunk.size(), MSG_NOSIGNAL) < 0)
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
      }
    });
    QCOMPARE(server2.readLine(&line, deadlineIn(10.0), &error), IoStatus::TooLong);
    QVERIFY(server2.bufferedInputBytes() <= kRobotMaxLineBytes + kRobotReceiveChunkBytes);
    done = true;
    server2.close();
    streamer.join();
  }
};

QTEST_GUILESS_MAIN(TestRobotProtocol)
#include "test_robot_protocol.moc"
