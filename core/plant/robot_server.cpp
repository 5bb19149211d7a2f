#include "core/plant/robot_server.h"

#include <QJsonArray>
#include <algorithm>
#include <cmath>
#include <poll.h>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace eq {
namespace {

constexpr int kPollMs = 20;

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

QJsonArray toArray(const Eigen::VectorXd& v) {
  QJsonArray a;
  for (Eigen::Index i = 0; i < v.size(); ++i) a.append(v[i]);
  return a;
}

QJsonObject refuse(const char* code, const std::string& message) {
  return {{"ok", false}, {"error", code}, {"message", QString::fromStdString(message)}};
}

// seed as a decimal string (64-bit) or a number below 2^53; false if neither
bool parseSeed(const QJsonValue& v, std::uint64_t* seed) {
  if (v.isUndefined()) {
    *seed = 1;
    return true;
  }
  if (v.isString()) {
    bool ok = false;
    *seed = v.toString().toULongLong(&ok);
    return ok;
  }
  const double d = v.toDouble(-1.0);
  if (!v.isDouble() || d < 0 || d > 9007199254740992.0 || d != std::floor(d)) return false;
  *seed = static_cast<std::uint64_t>(d);
  return true;
}

}  // namespace

RobotFault parseRobotFault(const std::string& text) {
  const std::size_t at = text.find('@');
  const std::string kind = text.substr(0, at);
  RobotFault f;
  if (kind == "garble") f.kind = RobotFault::Kind::Garble;
  else if (kind == "out-of-range") f.kind = RobotFault::Kind::OutOfRange;
  else if (kind == "stall") f.kind = RobotFault::Kind::Stall;
  else if (kind == "die") f.kind = RobotFault::Kind::Die;
  else
    throw std::invalid_argument("--inject-fault '" + text +
                                "': kind must be garble, out-of-range, stall or die (KIND@N)");
  if (at == std::string::npos || at + 1 >= text.size())
    throw std::invalid_argument("--inject-fault '" + text + "': expected KIND@N");
  try {
    std::size_t used = 0;
    f.at_request = std::stoi(text.substr(at + 1), &used);
    if (used != text.size() - at - 1) throw std::invalid_argument("trailing text");
  } catch (const std::exception&) {
    throw std::invalid_argument("--inject-fault '" + text + "': N must be an integer >= 1");
  }
  if (f.at_request < 1)
    throw std::invalid_argument("--inject-fault '" + text + "': N must be an integer >= 1");
  return f;
}

RobotServer::RobotServer(Plant& plant, RobotServerOptions options)
    : plant_(plant), options_(std::move(options)), info_(plant.info()) {
  if (info_.controlCount() < 1) throw std::invalid_argument("robot server: plant has no controls");
  u_ = info_.control_min;
  watchdog_s_ = options_.default_watchdog_s;
  last_message_ = std::chrono::steady_clock::now();
}

RobotServer::~RobotServer() = default;

void RobotServer::log(const std::string& line) const {
  if (options_.log) options_.log(line);
}

int RobotServer::listen() {
  listener_.listenOn(options_.host, options_.port);
  return listener_.port();
}

void RobotServer::zeroStimulation(const std::string& why) {
  const bool was_zero = (u_ - info_.control_min).cwiseAbs().maxCoeff() == 0.0;
  // a simulated body moves only inside `set`, so the zero takes effect with the next hold; a
  // bridge to a real robot would command zero pressure here
  u_ = info_.control_min;
  if (!was_zero) log("zero stimulation: " + why);
}

void RobotServer::dropClient(std::size_t index, const std::string& why) {
  Client& c = clients_[index];
  if (isController(c)) {
    controller_seq_ = -1;
    zeroStimulation("controlling client left (" + why + ")");
  }
  log("client " + std::to_string(c.accepted_seq) + " disconnected (" + why + ")");
  clients_.erase(clients_.begin() + static_cast<long>(index));
}

bool RobotServer::serve(const std::atomic<bool>& stop) {
  if (listener_.fd() < 0) listen();
  // when serving ends, nobody may connect any more and every client sees its connection close
  auto finish = [this](bool result) {
    if (controller_seq_ >= 0) zeroStimulation("server shutting down");
    controller_seq_ = -1;
    clients_.clear();
    listener_.close();
    return result;
  };
  for (;;) {
    if (stop.load()) return finish(true);
    if (options_.once && had_controller_ && controller_seq_ < 0) {
      log("the controlling client has left; --once: exiting");
      return finish(true);
    }
    // wait for a connection or data (or the next watchdog check)
    std::vector<pollfd> fds;
    fds.push_back({listener_.fd(), POLLIN, 0});
    for (const Client& c : clients_) fds.push_back({c.socket.fd(), POLLIN, 0});
    ::poll(fds.data(), fds.size(), kPollMs);
    if (fds[0].revents & POLLIN) {
      for (LineSocket s = listener_.acceptOne(); s.valid(); s = listener_.acceptOne()) {
        Client c;
        c.socket = std::move(s);
        c.accepted_seq = ++accept_seq_;
        log("client " + std::to_string(c.accepted_seq) + " connected");
        clients_.push_back(std::move(c));
      }
    }
    // read and answer every complete line; then handle closed connections
    for (std::size_t i = 0; i < clients_.size();) {
      Client& c = clients_[i];
      std::string error;
      IoStatus st = IoStatus::Ok;
      while (st == IoStatus::Ok) st = c.socket.fill(&error);
      std::string line;
      bool die = false, drop = false;
      while (!drop && c.socket.takeLine(&line)) {
        if (isController(c)) last_message_ = std::chrono::steady_clock::now();
        const std::string reply = handle(c, line, &die);
        if (die) {
          log("injected fault: die at request " + std::to_string(requests_));
          return finish(false);
        }
        if (!reply.empty() &&
            c.socket.writeLine(reply, deadlineIn(1.0), &error) != IoStatus::Ok)
          drop = true;
      }
      if (c.socket.overflowing()) {
        c.socket.writeLine(encodeMessage(refuse("malformed", "line longer than 1 MiB")),
                           deadlineIn(0.1));
        drop = true;
        error = "line too long";
      }
      if (drop || st == IoStatus::Closed || st == IoStatus::Error) {
        dropClient(i, error.empty() ? "closed" : error);
        continue;
      }
      ++i;
    }
    // watchdog: a controller that went quiet while the body is stimulated
    if (controller_seq_ >= 0 && !watchdog_tripped_ &&
        (u_ - info_.control_min).cwiseAbs().maxCoeff() > 0.0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - last_message_).count() >
            watchdog_s_) {
      watchdog_tripped_ = true;
      zeroStimulation("watchdog: no message from the controlling client for " +
                      fmt(watchdog_s_) + " s");
    }
  }
}

std::string RobotServer::handle(Client& client, const std::string& line, bool* die) {
  ++requests_;
  const RobotFault& f = options_.fault;
  const bool fault_now = f.kind != RobotFault::Kind::None && requests_ >= f.at_request;
  if (fault_now && f.kind == RobotFault::Kind::Die) {
    *die = true;
    return {};
  }
  if (fault_now && f.kind == RobotFault::Kind::Stall) client.stalled = true;
  if (client.stalled) return {};
  if (fault_now && f.kind == RobotFault::Kind::Garble && requests_ == f.at_request) {
    log("injected fault: garbled reply to request " + std::to_string(requests_));
    return "\x01{garbled \"ok\": tru";
  }
  QJsonObject request, reply;
  std::string error;
  if (!decodeMessage(line, &request, &error)) {
    reply = refuse("malformed", error);
  } else {
    reply = dispatch(client, request);
    if (request.contains("id")) reply.insert("id", request.value("id"));
  }
  // out-of-range: the first read at or after request N reports the hand 1000 m away
  if (fault_now && f.kind == RobotFault::Kind::OutOfRange && reply.contains("x")) {
    if (!fault_done_) {
      fault_done_ = true;
      log("injected fault: out-of-range reading at request " + std::to_string(requests_));
      QJsonArray x;
      for (std::size_t i = 0; i < info_.observation_names.size(); ++i) x.append(1000.0);
      reply.insert("x", x);
    }
  }
  return encodeMessage(reply);
}

QJsonObject RobotServer::dispatch(Client& client, const QJsonObject& request) {
  const QString cmd = request.value("cmd").toString();
  if (cmd == "hello") return helloReply(client, request);
  if (!client.said_hello) return refuse("bad_request", "say hello first");
  if (cmd == "status") {
    return {{"ok", true},
            {"t", plant_.time_s()},
            {"u", toArray(u_)},
            {"speed", plant_.handSpeed_m_per_s()},
            {"ready", plant_.settleReady()},
            {"stopped", stopped_ || client.stopped},
            {"watchdog_tripped", watchdog_tripped_},
            {"controller", isController(client)},
            {"watchdog_s", watchdog_s_}};
  }
  if (cmd == "read") {
    const Eigen::VectorXd x = plant_.observe();
    return {{"ok", true}, {"t", plant_.time_s()}, {"x", toArray(x)}};
  }
  if (cmd == "stop") {
    stopped_ = true;
    for (Client& c : clients_) c.stopped = true;
    zeroStimulation("emergency stop from client " + std::to_string(client.accepted_seq));
    log("EMERGENCY STOP (client " + std::to_string(client.accepted_seq) + ")");
    return {{"ok", true}, {"stopped", true}};
  }
  if (cmd == "reset") {
    QJsonObject refusal;
    if (!takeControl(client, &refusal)) return refusal;
    std::uint64_t seed = 1;
    if (!parseSeed(request.value("seed"), &seed))
      return refuse("bad_request", "seed must be a decimal string or an integer below 2^53");
    plant_.reset(seed);
    u_ = info_.control_min;
    watchdog_tripped_ = false;
    return {{"ok", true}, {"t", plant_.time_s()}};
  }
  if (cmd == "set") return setReply(client, request);
  return refuse("unknown_command",
                "'" + cmd.toStdString() + "' (known: hello, reset, set, read, status, stop)");
}

QJsonObject RobotServer::helloReply(Client& client, const QJsonObject& request) {
  const int version = request.value("version").toInt(-1);
  if (version != kRobotProtocolVersion)
    return refuse("version", "this server speaks version " + std::to_string(kRobotProtocolVersion) +
                                 ", the client asked for " + std::to_string(version));
  client.said_hello = true;
  const double asked = request.value("watchdog_s").toDouble(options_.default_watchdog_s);
  if (controller_seq_ < 0 || isController(client))
    watchdog_s_ = std::clamp(std::isfinite(asked) ? asked : options_.default_watchdog_s, 0.05,
                             options_.max_watchdog_s);
  QJsonArray controls, observations, pairs, unpaired;
  for (int i = 0; i < info_.controlCount(); ++i)
    controls.append(QJsonObject{{"name", QString::fromStdString(info_.control_names[i])},
                                {"min", info_.control_min[i]},
                                {"max", info_.control_max[i]}});
  for (const std::string& name : info_.observation_names)
    observations.append(QJsonObject{{"name", QString::fromStdString(name)},
                                    {"min", -options_.observation_limit_m},
                                    {"max", options_.observation_limit_m}});
  for (const auto& [a, b] : info_.antagonist_pairs) pairs.append(QJsonArray{a, b});
  for (int k : info_.unpaired_controls) unpaired.append(k);
  return {{"ok", true},
          {"version", kRobotProtocolVersion},
          {"server", "equilibria robot-server"},
          {"plant", QString::fromStdString(info_.kind)},
          {"controls", controls},
          {"observations", observations},
          {"antagonist_pairs", pairs},
          {"unpaired", unpaired},
          {"deterministic", info_.is_deterministic},
          {"clock", "simulated"},
          {"watchdog_s", watchdog_s_},
          {"max_hold_s", options_.max_hold_s}};
}

bool RobotServer::takeControl(Client& client, QJsonObject* refusal) {
  if (client.stopped) {
    *refusal = refuse("stopped", "emergency stop is latched (zero stimulation)");
    return false;
  }
  // a connection opened after an emergency stop that takes control is a deliberate restart
  if (stopped_) {
    stopped_ = false;
    log("emergency stop released by a new session (client " +
        std::to_string(client.accepted_seq) + ")");
  }
  if (controller_seq_ >= 0 && !isController(client)) {
    *refusal = refuse("busy", "another client controls the robot");
    return false;
  }
  if (!isController(client)) {
    controller_seq_ = client.accepted_seq;
    had_controller_ = true;
    last_message_ = std::chrono::steady_clock::now();
    log("client " + std::to_string(client.accepted_seq) + " controls the plant (watchdog " +
        fmt(watchdog_s_) + " s)");
  }
  return true;
}

QJsonObject RobotServer::setReply(Client& client, const QJsonObject& request) {
  QJsonObject refusal;
  if (!takeControl(client, &refusal)) return refusal;
  if (watchdog_tripped_)
    return refuse("watchdog", "no message for " + fmt(watchdog_s_) +
                                  " s: stimulation was set to zero; reset first");
  // u: one finite entry per control, inside the limits (refused, never clamped)
  const QJsonArray a = request.value("u").toArray();
  const int m = info_.controlCount();
  if (!request.value("u").isArray() || a.size() != m)
    return refuse("bad_request", "u must be an array of " + std::to_string(m) + " numbers");
  Eigen::VectorXd u(m);
  for (int i = 0; i < m; ++i) {
    if (!a[i].isDouble()) return refuse("bad_request", "u[" + std::to_string(i) + "] is not a number");
    u[i] = a[i].toDouble();
    if (!std::isfinite(u[i]) || u[i] < info_.control_min[i] || u[i] > info_.control_max[i])
      return refuse("out_of_range", "u[" + std::to_string(i) + "] (" + info_.control_names[i] +
                                        ") = " + fmt(u[i]) + " is outside [" +
                                        fmt(info_.control_min[i]) + ", " +
                                        fmt(info_.control_max[i]) + "]");
  }
  const QJsonValue hv = request.value("hold_s");
  const double hold = hv.isUndefined() ? 0.0 : hv.toDouble(std::nan(""));
  if (!std::isfinite(hold) || hold < 0.0 || hold > options_.max_hold_s)
    return refuse("out_of_range", "hold_s = " + fmt(hold) + " is outside [0, " +
                                      fmt(options_.max_hold_s) + "]");
  u_ = u;
  if (hold > 0.0) {  // a zero hold only records the set point (time passes only in holds)
    const StepResult r = plant_.advance(u, hold);
    if (!r.ok()) return refuse(stepStatusName(r.status), r.message);
  }
  QJsonObject reply{{"ok", true},
                    {"t", plant_.time_s()},
                    {"speed", plant_.handSpeed_m_per_s()},
                    {"ready", plant_.settleReady()}};
  const PlantSnapshot snap = plant_.snapshot();
  if (snap.joint_angles_rad.size() > 0) reply.insert("q", toArray(snap.joint_angles_rad));
  return reply;
}

}  // namespace eq
