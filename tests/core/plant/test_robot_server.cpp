// Tests for core/plant/robot_server.{h,cpp}. Conformance: the server does what
// docs/robot-protocol.md says, checked by playing every `exchange` block of the document and
// comparing the error table with robotErrors(), so that the two cannot drift apart. Robustness
// (issue 16.6): a flooding client cannot delay the controller's replies or the watchdog, or
// make the server grow; idle connections are closed; out of descriptors it backs off; a burst
// of connections is served at once.
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QRegularExpression>
#include <QtTest>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <fcntl.h>
#include <fstream>
#include <map>
#include <mutex>
#include <sys/resource.h>
#include <sys/socket.h>
#include <thread>
#include <unistd.h>

#include "core/plant/robot_protocol.h"
#include "core/plant/robot_socket.h"
#include "core/project/plant_factory.h"
#include "core/project/project.h"
#include "tests/support/robot_server_thread.h"

using namespace eq;
using Clock = std::chrono::steady_clock;

namespace {

const char* kDocument = EQ_PROJECTS_DIR "/../docs/robot-protocol.md";

QString readText(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) qFatal("cannot read %s", qPrintable(path));
  return QString::fromUtf8(f.readAll());
}

// the served plant of the document's examples
std::unique_ptr<eq_test::RobotServerThread> documentServer(RobotServerOptions options = {}) {
  const Project project = loadProject(EQ_PROJECTS_DIR "/pneumatic-robot.json");
  std::unique_ptr<Plant> plant = makePlant(project);
  plant->reset(project.seed);  // as `equilibria robot-server` does
  return std::make_unique<eq_test::RobotServerThread>(std::move(plant), options);
}

LineSocket connectTo(int port) {
  std::string error;
  LineSocket s = LineSocket::connectTo("127.0.0.1", port, 5.0, &error);
  if (!s.valid()) qFatal("cannot connect: %s", error.c_str());
  return s;
}

// ---- the document's exchanges ---------------------------------------------------------

struct Step {
  enum Kind { Send, Expect, Close, Wait } kind;
  QString connection;  // "A", "B", ...
  QString text;        // the JSON line (Send, Expect)
  double seconds{0.0};
  int line_number{0};
};

struct Exchange {
  int first_line{0};
  std::vector<Step> steps;
};

std::vector<Exchange> documentExchanges() {
  const QStringList lines = readText(kDocument).split('\n');
  std::vector<Exchange> out;
  const QRegularExpression message("^([A-Z]?)([<>]) (.*)$");
  const QRegularExpression closes("^\\(([A-Z]) closes\\)$");
  const QRegularExpression wait("^\\((\\d+(?:\\.\\d+)?) s pass\\)$");
  bool inside = false;
  for (int i = 0; i < lines.size(); ++i) {
    const QString& line = lines[i];
    if (!inside) {
      if (line.trimmed() == "```exchange") {
        inside = true;
        out.push_back({i + 1, {}});
      }
      continue;
    }
    if (line.trimmed() == "```") {
      inside = false;
      continue;
    }
    std::vector<Step>& steps = out.back().steps;
    QRegularExpressionMatch m;
    if (line.startsWith(' ')) {  // continues the message above
      if (steps.empty() || steps.back().kind > Step::Expect)
        qFatal("robot-protocol.md:%d: continuation of nothing", i + 1);
      steps.back().text += " " + line.trimmed();
    } else if ((m = message.match(line)).hasMatch()) {
      const QString who = m.captured(1).isEmpty() ? "A" : m.captured(1);
      steps.push_back(
          {m.captured(2) == ">" ? Step::Send : Step::Expect, who, m.captured(3), 0, i + 1});
    } else if ((m = closes.match(line)).hasMatch()) {
      steps.push_back({Step::Close, m.captured(1), {}, 0, i + 1});
    } else if ((m = wait.match(line)).hasMatch()) {
      steps.push_back({Step::Wait, {}, {}, m.captured(1).toDouble(), i + 1});
    } else if (!line.trimmed().isEmpty()) {
      qFatal("robot-protocol.md:%d: not a step of an exchange: %s", i + 1, qPrintable(line));
    }
  }
  return out;
}

// numbers of the expected text become marked strings, so that their written form (and so
// their precision) survives the JSON parse
QString markNumbers(const QString& json) {
  QString out;
  bool in_string = false;
  for (int i = 0; i < json.size(); ++i) {
    const QChar c = json[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < json.size())
        out += json[++i];
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
      out += c;
    } else if (c == '-' || c.isDigit()) {
      int j = i;
      while (j < json.size() && QString("-+.eE0123456789").contains(json[j])) ++j;
      out += "\"#num:" + json.mid(i, j - i) + "\"";
      i = j - 1;
    } else {
      out += c;
    }
  }
  return out;
}

// empty if `actual` matches `expected` (the document's rule), else what differs
QString mismatch(const QJsonValue& expected, const QJsonValue& actual, const QString& path) {
  if (expected.isString() && expected.toString().startsWith("#num:")) {
    const QString text = expected.toString().mid(5);
    if (!actual.isDouble()) return path + ": expected a number " + text;
    const double want = text.toDouble(), got = actual.toDouble();
    const int dot = text.indexOf('.');
    const double tolerance = dot < 0 ? 0.0 : std::pow(10.0, -(text.size() - dot - 1));
    if (std::abs(got - want) > tolerance * (1 + 1e-9))
      return path + ": expected " + text + ", got " + QString::number(got, 'g', 17);
    return {};
  }
  if (expected.type() != actual.type())
    return path + ": expected " +
           QJsonDocument(QJsonArray{expected}).toJson(QJsonDocument::Compact) + ", got " +
           QJsonDocument(QJsonArray{actual}).toJson(QJsonDocument::Compact);
  if (expected.isObject()) {
    const QJsonObject e = expected.toObject(), a = actual.toObject();
    for (const QString& key : a.keys())
      if (!e.contains(key)) return path + ": unexpected field '" + key + "'";
    for (const QString& key : e.keys()) {
      if (!a.contains(key)) return path + ": missing field '" + key + "'";
      const QString m = mismatch(e.value(key), a.value(key), path + "." + key);
      if (!m.isEmpty()) return m;
    }
    return {};
  }
  if (expected.isArray()) {
    const QJsonArray e = expected.toArray(), a = actual.toArray();
    if (e.size() != a.size())
      return path + QString(": expected %1 entries, got %2").arg(e.size()).arg(a.size());
    for (int i = 0; i < e.size(); ++i) {
      const QString m = mismatch(e[i], a[i], path + "[" + QString::number(i) + "]");
      if (!m.isEmpty()) return m;
    }
    return {};
  }
  return expected == actual
             ? QString()
             : path + ": expected " +
                   QJsonDocument(QJsonArray{expected}).toJson(QJsonDocument::Compact) + ", got " +
                   QJsonDocument(QJsonArray{actual}).toJson(QJsonDocument::Compact);
}

// ---- measuring -------------------------------------------------------------------------

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// peak resident set size of this process [MB] (VmHWM)
double peakRss_MB() {
  std::ifstream status("/proc/self/status");
  std::string key;
  double kb = 0.0;
  while (status >> key) {
    if (key == "VmHWM:") {
      status >> kb;
      return kb / 1024.0;
    }
    status.ignore(1 << 12, '\n');
  }
  return 0.0;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5));
  return v[k];
}

// sends raw bytes without blocking for long; false once the peer is gone
bool sendSome(int fd, const std::string& data) {
  const ssize_t n = ::send(fd, data.data(), data.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return true;
  }
  return n >= 0;
}

const std::string kHello = R"({"cmd":"hello","version":1})";

// AddressSanitizer keeps freed memory in quarantine (256 MB by default): RSS then grows with
// the bytes streamed, not with what the server holds
#if defined(__SANITIZE_ADDRESS__)
constexpr double kRssGrowthBound_MB = 400.0;
#else
constexpr double kRssGrowthBound_MB = 100.0;
#endif

}  // namespace

class TestRobotServer : public QObject {
  Q_OBJECT
 private slots:
  // ---- conformance with docs/robot-protocol.md ----
  void documentHasExchanges() { QVERIFY(documentExchanges().size() >= 6); }

  void everyExchangeOfTheDocumentHolds_data() {
    QTest::addColumn<int>("index");
    const std::vector<Exchange> all = documentExchanges();
    for (std::size_t i = 0; i < all.size(); ++i)
      QTest::newRow(qPrintable(QString("robot-protocol.md:%1").arg(all[i].first_line))) << int(i);
  }
  void everyExchangeOfTheDocumentHolds() {
    QFETCH(int, index);
    const Exchange exchange = documentExchanges()[static_cast<std::size_t>(index)];
    auto server = documentServer();
    std::map<QString, LineSocket> connections;
    const bool print_replies = qEnvironmentVariableIsSet("EQ_PRINT_REPLIES");
    QString mismatches;
    for (const Step& step : exchange.steps) {
      const QString where = QString("robot-protocol.md:%1").arg(step.line_number);
      if (step.kind == Step::Wait) {
        std::this_thread::sleep_for(std::chrono::duration<double>(step.seconds));
        continue;
      }
      if (!connections.count(step.connection))
        connections.emplace(step.connection, connectTo(server->port()));
      LineSocket& socket = connections[step.connection];
      if (step.kind == Step::Close) {
        socket.close();
        std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the server sees it
      } else if (step.kind == Step::Send) {
        QVERIFY2(socket.writeLine(step.text.toStdString(), deadlineIn(5.0)) == IoStatus::Ok,
                 qPrintable(where));
      } else {
        std::string line, error;
        QVERIFY2(socket.readLine(&line, deadlineIn(10.0), &error) == IoStatus::Ok,
                 qPrintable(where + ": no reply: " + QString::fromStdString(error)));
        QJsonParseError parse;
        const QJsonDocument expected =
            QJsonDocument::fromJson(markNumbers(step.text).toUtf8(), &parse);
        QVERIFY2(parse.error == QJsonParseError::NoError,
                 qPrintable(where + ": the expected reply is not JSON: " + parse.errorString()));
        const QJsonDocument actual = QJsonDocument::fromJson(QByteArray::fromStdString(line));
        const QString m = mismatch(expected.object(), actual.object(), "reply");
        // EQ_PRINT_REPLIES=1 prints every reply (to write an example) and goes on past a
        // mismatch, failing at the end
        if (print_replies) qInfo("%s: %s", qPrintable(where), line.c_str());
        if (!m.isEmpty()) {
          mismatches += where + ": " + m + "\n  got: " + QString::fromStdString(line) + "\n";
          if (!print_replies) break;
        }
      }
    }
    QVERIFY2(mismatches.isEmpty(), qPrintable(mismatches));
  }

  void documentedErrorTableIsTheServersList() {
    const QStringList lines = readText(kDocument).split('\n');
    const QRegularExpression row("^\\| `([a-z_]+)` \\| ([^|]+) \\|");
    std::vector<std::pair<std::string, std::string>> documented;
    for (const QString& line : lines) {
      const QRegularExpressionMatch m = row.match(line);
      if (m.hasMatch())
        documented.emplace_back(m.captured(1).toStdString(), m.captured(2).trimmed().toStdString());
    }
    const std::vector<RobotErrorInfo>& errors = robotErrors();
    QCOMPARE(documented.size(), errors.size());
    for (std::size_t i = 0; i < errors.size(); ++i) {
      QCOMPARE(documented[i].first, std::string(errors[i].code));
      QCOMPARE(documented[i].second, std::string(errors[i].meaning));
    }
  }

  // ---- rules without an example (a line of a megabyte does not fit in a document) ----
  void overlongLinesAreRefusedAndTheConnectionClosed() {
    auto server = documentServer();
    for (const bool terminated : {true, false}) {
      LineSocket s = connectTo(server->port());
      const std::string line(kRobotMaxLineBytes + 1, ' ');  // blanks: valid JSON padding
      std::thread writer([&] {
        s.writeLine(line + (terminated ? "{\"cmd\":\"status\"}" : ""), deadlineIn(10.0));
      });
      std::string reply, error;
      QCOMPARE(s.readLine(&reply, deadlineIn(10.0), &error), IoStatus::Ok);
      writer.join();
      QVERIFY2(QString::fromStdString(reply).contains(
                   "\"error\":\"malformed\",\"message\":\"line longer than 1048576 bytes\""),
               reply.c_str());
      QVERIFY(s.readLine(&reply, deadlineIn(5.0), &error) != IoStatus::Ok);  // closed
    }
    // a line of exactly the limit is read (and answered as the JSON it is)
    LineSocket s = connectTo(server->port());
    const std::string padded = std::string(kRobotMaxLineBytes - kHello.size(), ' ') + kHello;
    std::thread writer([&] { s.writeLine(padded, deadlineIn(10.0)); });
    std::string reply;
    QCOMPARE(s.readLine(&reply, deadlineIn(10.0)), IoStatus::Ok);
    writer.join();
    QVERIFY2(QString::fromStdString(reply).contains("\"ok\":true"), reply.c_str());
  }

  void connectionsThatNeverSayHelloAreClosed() {
    RobotServerOptions o;
    o.hello_timeout_s = 0.3;
    auto server = documentServer(o);
    LineSocket quiet = connectTo(server->port());
    LineSocket polite = connectTo(server->port());
    QCOMPARE(polite.writeLine(kHello, deadlineIn(2.0)), IoStatus::Ok);
    std::string line, error;
    QCOMPARE(polite.readLine(&line, deadlineIn(2.0)), IoStatus::Ok);
    const auto t0 = Clock::now();
    QCOMPARE(quiet.readLine(&line, deadlineIn(5.0), &error), IoStatus::Closed);
    QVERIFY(secondsSince(t0) < 3.0);
    // the one that said hello stays
    QCOMPARE(polite.writeLine(R"({"cmd":"status"})", deadlineIn(2.0)), IoStatus::Ok);
    QCOMPARE(polite.readLine(&line, deadlineIn(2.0)), IoStatus::Ok);
  }

  void aBurstOfFiftyConnectionsIsServedAtOnce() {
    auto server = documentServer();
    const auto t0 = Clock::now();
    std::vector<LineSocket> clients;
    for (int i = 0; i < 50; ++i) clients.push_back(connectTo(server->port()));
    for (LineSocket& c : clients) QCOMPARE(c.writeLine(kHello, deadlineIn(5.0)), IoStatus::Ok);
    std::string line;
    for (LineSocket& c : clients) QCOMPARE(c.readLine(&line, deadlineIn(10.0)), IoStatus::Ok);
    const double seconds = secondsSince(t0);
    qInfo("burst of 50 connections, each answered its hello: %.3f s", seconds);
    QVERIFY2(seconds < 3.0, qPrintable(QString::number(seconds)));  // was 5.6 s with backlog 8
  }

  void outOfDescriptorsTheServerBacksOff() {
    std::mutex mutex;
    int refusals = 0;
    RobotServerOptions o;
    o.log = [&](const std::string& line) {
      if (line.find("cannot accept") != std::string::npos) {
        std::lock_guard<std::mutex> lock(mutex);
        ++refusals;
      }
    };
    auto server = documentServer(o);
    // leave this process exactly one free descriptor: for our side of the connection
    rlimit old{};
    getrlimit(RLIMIT_NOFILE, &old);
    std::vector<int> spare;
    rlimit low = old;
    const int next_fd = ::open("/dev/null", O_RDONLY);
    ::close(next_fd);
    low.rlim_cur = static_cast<rlim_t>(next_fd + 16);
    QVERIFY(setrlimit(RLIMIT_NOFILE, &low) == 0);
    for (int fd = ::open("/dev/null", O_RDONLY); fd >= 0; fd = ::open("/dev/null", O_RDONLY))
      spare.push_back(fd);
    QVERIFY(!spare.empty());
    ::close(spare.back());
    spare.pop_back();
    std::string error;
    LineSocket client = LineSocket::connectTo("127.0.0.1", server->port(), 2.0, &error);
    QVERIFY2(client.valid(), error.c_str());  // in the backlog; the server cannot accept it
    auto count = [&] {
      std::lock_guard<std::mutex> lock(mutex);
      return refusals;
    };
    const auto t0 = Clock::now();
    while (count() == 0 && secondsSince(t0) < 5.0)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const int first = count();
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const int seen = count() - first;
    for (int fd : spare) ::close(fd);
    setrlimit(RLIMIT_NOFILE, &old);
    qInfo("accept failures logged in 0.5 s out of descriptors: %d", seen);
    QVERIFY(first >= 1);
    QVERIFY2(seen <= 10, qPrintable(QString::number(seen)));  // backoff 0.1 s: about 5
    // with descriptors back, the waiting connection is served
    QCOMPARE(client.writeLine(kHello, deadlineIn(2.0)), IoStatus::Ok);
    std::string line;
    QCOMPARE(client.readLine(&line, deadlineIn(3.0)), IoStatus::Ok);
  }

  // ---- issue 16.6: floods do not reach the controller or the watchdog ----
  void floodingClientsDoNotDelayTheControllerOrTheWatchdog() {
    std::atomic<double> watchdog_at{-1.0};
    const auto t_start = Clock::now();
    RobotServerOptions o;
    o.log = [&](const std::string& line) {
      if (line.find("zero stimulation: watchdog") != std::string::npos)
        watchdog_at = secondsSince(t_start);
    };
    auto server = documentServer(o);
    const int port = server->port();
    const double rss_before_MB = peakRss_MB();
    std::atomic<bool> done{false};
    std::atomic<long long> streamed{0}, piped{0}, unread{0};
    std::vector<std::thread> flood;
    // 1. an endless line, reconnecting whenever the server closes it
    flood.emplace_back([&] {
      const std::string chunk(65536, 'x');
      while (!done) {
        LineSocket s = connectTo(port);
        while (!done && sendSome(s.fd(), chunk)) streamed += 65536;
      }
    });
    // 2. pipelined requests whose replies are never read
    flood.emplace_back([&] {
      LineSocket s = connectTo(port);
      std::string batch = kHello + "\n";
      for (int i = 0; i < 2000; ++i) batch += "{\"cmd\":\"status\"}\n";
      while (!done && sendSome(s.fd(), batch)) unread += 2000;
    });
    // 3. tiny pipelined lines whose replies are read
    flood.emplace_back([&] {
      LineSocket s = connectTo(port);
      std::string batch = kHello + "\n";
      for (int i = 0; i < 1000; ++i) batch += "{\"cmd\":\"status\"}\n";
      char sink[65536];
      while (!done && sendSome(s.fd(), batch)) {
        piped += 1000;
        while (::recv(s.fd(), sink, sizeof sink, MSG_DONTWAIT) > 0) {
        }
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the flood is on
    // the controller: short holds, each reply timed
    LineSocket c = connectTo(port);
    std::string line, error;
    auto ask = [&](const std::string& request, double* seconds) {
      const auto t0 = Clock::now();
      if (c.writeLine(request, deadlineIn(10.0), &error) != IoStatus::Ok) return false;
      if (c.readLine(&line, deadlineIn(10.0), &error) != IoStatus::Ok) return false;
      if (seconds) *seconds = secondsSince(t0);
      return true;
    };
    QVERIFY(ask(R"({"cmd":"hello","version":1,"watchdog_s":0.5})", nullptr));
    QVERIFY(ask(R"({"cmd":"reset","seed":"1"})", nullptr));
    std::vector<double> latency_s;
    for (int i = 0; i < 300; ++i) {
      double s = 0.0;
      QVERIFY2(ask(R"({"cmd":"set","u":[0.2,0.4,0.2,0.2,0.2],"hold_s":0.001})", &s), error.c_str());
      QVERIFY2(QString::fromStdString(line).contains("\"ok\":true"), line.c_str());
      latency_s.push_back(s);
    }
    // then the controller goes quiet, stimulated
    const double quiet_from = secondsSince(t_start);
    while (watchdog_at < 0 && secondsSince(t_start) < quiet_from + 5.0)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const double watchdog_delay_s = watchdog_at - quiet_from;
    done = true;
    for (std::thread& t : flood) t.join();
    const double rss_after_MB = peakRss_MB();
    double sum = 0.0;
    for (double s : latency_s) sum += s;
    const double p50 = percentile(latency_s, 0.5), p99 = percentile(latency_s, 0.99);
    const double max = percentile(latency_s, 1.0);
    char load[128] = "?";
    if (FILE* f = std::fopen("/proc/loadavg", "r")) {
      if (!std::fgets(load, sizeof load, f)) load[0] = 0;
      std::fclose(f);
    }
    qInfo(
        "flood: %.0f MB streamed without a newline, %lld pipelined requests (replies "
        "read), %lld (replies unread)",
        streamed / 1e6, static_cast<long long>(piped), static_cast<long long>(unread));
    qInfo(
        "controller set (1 ms hold) round trip: median %.2f ms, p99 %.2f ms, max %.2f ms "
        "(mean %.2f ms, %zu requests)",
        1e3 * p50, 1e3 * p99, 1e3 * max, 1e3 * sum / latency_s.size(), latency_s.size());
    qInfo("watchdog 0.5 s fired after %.3f s of silence", watchdog_delay_s);
    qInfo("peak RSS of the test process: %.1f MB before the flood, %.1f MB after", rss_before_MB,
          rss_after_MB);
    qInfo("load average: %s", load);
    // generous bounds (the machine is shared); the figures above are what to look at
    QVERIFY2(p99 < 0.2, qPrintable(QString("p99 %1 s").arg(p99)));
    QVERIFY2(watchdog_delay_s > 0.45 && watchdog_delay_s < 1.0,
             qPrintable(QString("watchdog after %1 s").arg(watchdog_delay_s)));
    QVERIFY2(rss_after_MB - rss_before_MB < kRssGrowthBound_MB,
             qPrintable(QString("RSS grew by %1 MB").arg(rss_after_MB - rss_before_MB)));
  }

  void aClientThatDoesNotReadIsNotReadEither() {
    auto server = documentServer();
    LineSocket s = connectTo(server->port());
    std::string batch = kHello + "\n";
    for (int i = 0; i < 1000; ++i) batch += "{\"cmd\":\"status\"}\n";
    // send until the kernel's buffers are full: the server stopped reading
    long long sent = 0;
    const auto t0 = Clock::now();
    int stuck_ms = 0;
    while (stuck_ms < 300 && secondsSince(t0) < 20.0) {
      const ssize_t n = ::send(s.fd(), batch.data(), batch.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n > 0) {
        sent += n;
        stuck_ms = 0;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        stuck_ms += 10;
      }
    }
    qInfo("a client that never reads got %.1f MB in before the server stopped reading it",
          sent / 1e6);
    QVERIFY2(stuck_ms >= 300, "the server kept reading a client that reads nothing");
    QVERIFY(sent < 64LL * 1024 * 1024);
    // others are served meanwhile
    LineSocket other = connectTo(server->port());
    std::string line;
    QCOMPARE(other.writeLine(kHello, deadlineIn(2.0)), IoStatus::Ok);
    QCOMPARE(other.readLine(&line, deadlineIn(2.0)), IoStatus::Ok);
  }

  void onceEndsWhenTheFirstControllerLeavesEvenAfterAStop() {
    RobotServerOptions o;
    o.once = true;
    auto server = documentServer(o);
    LineSocket c = connectTo(server->port()), e = connectTo(server->port());
    std::string line;
    for (const char* request : {R"({"cmd":"hello","version":1})", R"({"cmd":"reset"})"}) {
      QCOMPARE(c.writeLine(request, deadlineIn(2.0)), IoStatus::Ok);
      QCOMPARE(c.readLine(&line, deadlineIn(2.0)), IoStatus::Ok);
    }
    for (const char* request : {R"({"cmd":"hello","version":1})", R"({"cmd":"stop"})"}) {
      QCOMPARE(e.writeLine(request, deadlineIn(2.0)), IoStatus::Ok);
      QCOMPARE(e.readLine(&line, deadlineIn(2.0)), IoStatus::Ok);
    }
    QVERIFY2(QString::fromStdString(line).contains("\"stopped\":true"), line.c_str());
    c.close();  // the stopped learner leaves: the server ends, and closes the estop's connection
    std::string error;
    QCOMPARE(e.readLine(&line, deadlineIn(3.0), &error), IoStatus::Closed);
  }

  // ---- zero stimulation on every stop path ----
  void everyStopPathZeroesTheStimulation_data() {
    QTest::addColumn<QString>("path");
    QTest::newRow("controller closes") << "close";
    QTest::newRow("emergency stop") << "stop";
    QTest::newRow("watchdog") << "watchdog";
    QTest::newRow("overlong line") << "overlong";
    QTest::newRow("server shuts down") << "shutdown";
  }
  void everyStopPathZeroesTheStimulation() {
    QFETCH(QString, path);
    std::mutex mutex;
    std::vector<std::string> zeroes;
    RobotServerOptions o;
    o.log = [&](const std::string& line) {
      std::lock_guard<std::mutex> lock(mutex);
      if (line.rfind("zero stimulation", 0) == 0) zeroes.push_back(line);
    };
    auto server = documentServer(o);
    LineSocket c = connectTo(server->port());
    std::string line;
    for (const char* request : {R"({"cmd":"hello","version":1,"watchdog_s":0.2})",
                                R"({"cmd":"set","u":[0.2,0.4,0.2,0.2,0.2],"hold_s":0.01})"}) {
      QCOMPARE(c.writeLine(request, deadlineIn(2.0)), IoStatus::Ok);
      QCOMPARE(c.readLine(&line, deadlineIn(2.0)), IoStatus::Ok);
    }
    if (path == "close") c.close();
    if (path == "stop") {
      LineSocket e = connectTo(server->port());
      e.writeLine(kHello, deadlineIn(2.0));
      e.readLine(&line, deadlineIn(2.0));
      e.writeLine(R"({"cmd":"stop"})", deadlineIn(2.0));
      e.readLine(&line, deadlineIn(2.0));
    }
    if (path == "watchdog") std::this_thread::sleep_for(std::chrono::milliseconds(500));
    if (path == "overlong") {
      std::thread writer(
          [&] { c.writeLine(std::string(kRobotMaxLineBytes + 10, 'x'), deadlineIn(10.0)); });
      c.readLine(&line, deadlineIn(10.0));
      writer.join();
    }
    if (path == "shutdown") server->shutdown();
    const auto t0 = Clock::now();
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!zeroes.empty()) break;
      }
      QVERIFY2(secondsSince(t0) < 5.0, "no zero stimulation");
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::lock_guard<std::mutex> lock(mutex);
    qInfo("%s", zeroes.front().c_str());
  }
};

QTEST_GUILESS_MAIN(TestRobotServer)
#include "test_robot_server.moc"
