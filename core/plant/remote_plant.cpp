#include "core/plant/remote_plant.h"

#include <QJsonArray>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace eq {
namespace {

constexpr double kRampChunk_s = 0.01;    // longest hold while a set point is still ramping
constexpr double kFarewell_s = 0.2;      // deadline of the best-effort zero on failure/exit

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string excerpt(const std::string& line) {
  std::string out;
  for (char c : line.substr(0, 60)) out += (c >= 32 && c < 127) ? c : '?';
  return "'" + out + (line.size() > 60 ? "...'" : "'");
}

QJsonArray toArray(const Eigen::VectorXd& v) {
  QJsonArray a;
  for (Eigen::Index i = 0; i < v.size(); ++i) a.append(v[i]);
  return a;
}

// a numeric array of `size` finite entries (size < 0: any); false if not
bool numbers(const QJsonValue& value, int size, Eigen::VectorXd* out) {
  if (!value.isArray()) return false;
  const QJsonArray a = value.toArray();
  if (size >= 0 && a.size() != size) return false;
  out->resize(a.size());
  for (int i = 0; i < a.size(); ++i) {
    if (!a[i].isDouble() || !std::isfinite(a[i].toDouble())) return false;
    (*out)[i] = a[i].toDouble();
  }
  return true;
}

std::string addressOf(const RobotConnection& c) {
  return "robot " + c.host + ":" + std::to_string(c.port);
}

void checkSettings(const RobotConnection& c) {
  auto positive = [](const char* name, double v) {
    if (!(v > 0.0 && std::isfinite(v)))
      throw std::invalid_argument(std::string("RobotConnection.") + name + " = " + fmt(v) +
                                  " must be > 0");
  };
  positive("connect_timeout_s", c.connect_timeout_s);
  positive("reply_timeout_s", c.reply_timeout_s);
  positive("reset_timeout_s", c.reset_timeout_s);
  positive("watchdog_s", c.watchdog_s);
  if (!(c.max_rate_per_s >= 0.0 && std::isfinite(c.max_rate_per_s)))
    throw std::invalid_argument("RobotConnection.max_rate_per_s = " + fmt(c.max_rate_per_s) +
                                " must be >= 0 (0 = no limit)");
  if (c.port < 1 || c.port > 65535)
    throw std::invalid_argument("RobotConnection.port = " + std::to_string(c.port) +
                                " is out of range [1, 65535]");
  if (c.host.empty()) throw std::invalid_argument("RobotConnection.host is empty");
}

// one request/reply on a fresh socket (estop); throws with the reason
QJsonObject exchange(LineSocket& socket, const RobotConnection& c, QJsonObject message,
                     long long id, double timeout_s) {
  message.insert("id", static_cast<double>(id));
  const Deadline deadline = deadlineIn(timeout_s);
  std::string error, line;
  const std::string cmd = message.value("cmd").toString().toStdString();
  if (socket.writeLine(encodeMessage(message), deadline, &error) != IoStatus::Ok)
    throw std::runtime_error(addressOf(c) + ": cannot send '" + cmd + "': " + error);
  if (socket.readLine(&line, deadline, &error) != IoStatus::Ok)
    throw std::runtime_error(addressOf(c) + ": no reply to '" + cmd + "': " + error);
  QJsonObject reply;
  if (!decodeMessage(line, &reply, &error))
    throw std::runtime_error(addressOf(c) + ": malformed reply to '" + cmd + "': " + error);
  if (!reply.value("ok").toBool())
    throw std::runtime_error(addressOf(c) + ": '" + cmd + "' refused: " +
                             reply.value("error").toString().toStdString() + ": " +
                             reply.value("message").toString().toStdString());
  return reply;
}

}  // namespace

RobotConnection parseRobotAddress(const std::string& text, RobotConnection base) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= text.size())
    throw std::invalid_argument("robot address '" + text + "': expected host:port");
  const std::string port_text = text.substr(colon + 1);
  int port = 0;
  for (char ch : port_text) {
    if (ch < '0' || ch > '9' || port > 65535)
      throw std::invalid_argument("robot address '" + text + "': port '" + port_text +
                                  "' is not a number in [1, 65535]");
    port = port * 10 + (ch - '0');
  }
  if (port < 1 || port > 65535)
    throw std::invalid_argument("robot address '" + text + "': port " + port_text +
                                " is out of range [1, 65535]");
  std::string host = text.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']')  // [::1]:7130
    host = host.substr(1, host.size() - 2);
  base.host = host;
  base.port = port;
  return base;
}

RemotePlant::RemotePlant(const RobotConnection& connection) : connection_(connection) {
  checkSettings(connection_);
  // connect and say hello, both within the connect timeout
  std::string error;
  socket_ = LineSocket::connectTo(connection_.host, connection_.port,
                                  connection_.connect_timeout_s, &error);
  if (!socket_.valid()) throw std::runtime_error(where() + ": cannot connect: " + error);
  QJsonObject hello{{"version", kRobotProtocolVersion},
                    {"client", "equilibria"},
                    {"watchdog_s", connection_.watchdog_s}};
  QJsonObject reply;
  StepResult refusal;
  if (!request("hello", hello, &reply, connection_.connect_timeout_s, &refusal))
    throw std::runtime_error(fault_.ok() ? refusal.message : fault_.message);
  handleHello(reply);
}

RemotePlant::~RemotePlant() {
  if (!socket_.valid()) return;
  // leave the robot unstimulated: zero, then close (the server also zeroes on disconnect)
  QJsonObject zero{{"cmd", "set"},
                   {"id", static_cast<double>(next_id_++)},
                   {"u", toArray(info_.control_min)},
                   {"hold_s", 0.0}};
  const Deadline deadline = deadlineIn(kFarewell_s);
  std::string line;
  if (socket_.writeLine(encodeMessage(zero), deadline) == IoStatus::Ok)
    socket_.readLine(&line, deadline);
  socket_.close();
}

std::string RemotePlant::where() const { return addressOf(connection_); }

void RemotePlant::handleHello(const QJsonObject& r) {
  auto bad = [&](const std::string& what) {
    socket_.close();
    throw std::runtime_error(where() + ": malformed hello reply: " + what);
  };
  if (r.value("version").toInt(-1) != kRobotProtocolVersion)
    bad("version " + std::to_string(r.value("version").toInt(-1)) + ", this client speaks " +
        std::to_string(kRobotProtocolVersion));
  served_kind_ = r.value("plant").toString("robot").toStdString();
  info_.kind = "remote";
  // controls: names and limits
  const QJsonArray controls = r.value("controls").toArray();
  if (controls.isEmpty()) bad("'controls' must list at least one control");
  const int m = controls.size();
  info_.control_min.resize(m);
  info_.control_max.resize(m);
  for (int i = 0; i < m; ++i) {
    const QJsonObject c = controls[i].toObject();
    const QJsonValue lo = c.value("min"), hi = c.value("max");
    if (!c.value("name").isString() || !lo.isDouble() || !hi.isDouble() ||
        !(lo.toDouble() <= hi.toDouble()) || !std::isfinite(lo.toDouble()) ||
        !std::isfinite(hi.toDouble()))
      bad("controls[" + std::to_string(i) + "] needs a name and finite min <= max");
    info_.control_names.push_back(c.value("name").toString().toStdString());
    info_.control_min[i] = lo.toDouble();
    info_.control_max[i] = hi.toDouble();
  }
  // observations: names and the range of a correct reading
  const QJsonArray obs = r.value("observations").toArray();
  if (obs.isEmpty()) bad("'observations' must list at least one observation");
  obs_min_.resize(obs.size());
  obs_max_.resize(obs.size());
  for (int i = 0; i < obs.size(); ++i) {
    const QJsonObject o = obs[i].toObject();
    if (!o.value("name").isString() || !o.value("min").isDouble() || !o.value("max").isDouble() ||
        !(o.value("min").toDouble() < o.value("max").toDouble()))
      bad("observations[" + std::to_string(i) + "] needs a name and min < max");
    info_.observation_names.push_back(o.value("name").toString().toStdString());
    obs_min_[i] = o.value("min").toDouble();
    obs_max_[i] = o.value("max").toDouble();
  }
  // antagonist pairs and lone controls for the exploration noise
  for (const QJsonValue& v : r.value("antagonist_pairs").toArray()) {
    const QJsonArray p = v.toArray();
    const int a = p.size() == 2 ? p[0].toInt(-1) : -1, b = p.size() == 2 ? p[1].toInt(-1) : -1;
    if (a < 0 || b < 0 || a >= m || b >= m || a == b)
      bad("antagonist_pairs entries must be two different control indices");
    info_.antagonist_pairs.emplace_back(a, b);
  }
  for (const QJsonValue& v : r.value("unpaired").toArray()) {
    const int k = v.toInt(-1);
    if (k < 0 || k >= m) bad("unpaired entries must be control indices");
    info_.unpaired_controls.push_back(k);
  }
  info_.has_exact_state = false;
  info_.is_deterministic = r.value("deterministic").toBool(false);
  // the robot must be the one the project expects
  if (!connection_.expected_controls.empty() &&
      connection_.expected_controls != info_.control_names) {
    auto join = [](const std::vector<std::string>& v) {
      std::string s;
      for (const std::string& x : v) s += (s.empty() ? "" : ",") + x;
      return s;
    };
    socket_.close();
    throw std::runtime_error(where() + ": announces controls (" + join(info_.control_names) +
                             ") but the project expects (" +
                             join(connection_.expected_controls) + ")");
  }
  u_cmd_ = info_.control_min;
  last_x_ = Eigen::VectorXd::Zero(obs.size());
}

void RemotePlant::latch(StepStatus status, const std::string& message) const {
  if (fault_.ok()) {
    fault_.status = status;
    fault_.time_s = time_s_;
    fault_.message = message;
  }
  if (!socket_.valid()) return;
  // best effort: zero stimulation, then drop the connection (the server zeroes on close too)
  QJsonObject zero{{"cmd", "set"},
                   {"id", static_cast<double>(next_id_++)},
                   {"u", toArray(info_.control_min)},
                   {"hold_s", 0.0}};
  socket_.writeLine(encodeMessage(zero), deadlineIn(kFarewell_s));
  socket_.close();
}

bool RemotePlant::request(const char* cmd, QJsonObject message, QJsonObject* reply,
                          double timeout_s, StepResult* refusal) const {
  if (!fault_.ok() || !socket_.valid()) {
    if (fault_.ok()) latch(StepStatus::Disconnected, where() + ": not connected");
    *refusal = fault_;
    return false;
  }
  const long long id = next_id_++;
  message.insert("cmd", cmd);
  message.insert("id", static_cast<double>(id));
  const Deadline deadline = deadlineIn(timeout_s);
  std::string error, line;
  const std::string what = std::string("'") + cmd + "'";
  // send, then wait for the one reply
  IoStatus s = socket_.writeLine(encodeMessage(message), deadline, &error);
  if (s == IoStatus::Ok) s = socket_.readLine(&line, deadline, &error);
  if (s == IoStatus::Timeout) {
    latch(StepStatus::Disconnected, where() + ": no reply to " + what + " within " +
                                        fmt(timeout_s) + " s (robot stalled?)");
  } else if (s == IoStatus::Closed) {
    latch(StepStatus::Disconnected,
          where() + ": connection lost during " + what + " (" + error + ")");
  } else if (s != IoStatus::Ok) {
    latch(StepStatus::Disconnected, where() + ": " + what + " failed: " + error);
  }
  if (s != IoStatus::Ok) {
    *refusal = fault_;
    return false;
  }
  // a reply is one JSON object with our id and an ok flag
  if (!decodeMessage(line, reply, &error)) {
    latch(StepStatus::Disconnected,
          where() + ": malformed reply to " + what + ": " + error + ": " + excerpt(line));
  } else if (!reply->value("id").isDouble() || reply->value("id").toDouble() != double(id)) {
    latch(StepStatus::Disconnected, where() + ": reply to " + what + " has id " +
                                        excerpt(encodeMessage({{"id", reply->value("id")}})) +
                                        ", expected " + std::to_string(id));
  } else if (!reply->value("ok").isBool()) {
    latch(StepStatus::Disconnected, where() + ": malformed reply to " + what + ": no 'ok' flag");
  }
  if (!fault_.ok()) {
    *refusal = fault_;
    return false;
  }
  if (reply->value("ok").toBool()) return true;
  // a refusal: simulated plant failures are per-step outcomes, the rest end the session
  const std::string code = reply->value("error").toString("unknown").toStdString();
  const std::string text = where() + " refused " + what + ": " + code + ": " +
                           reply->value("message").toString().toStdString();
  if (code == "diverged" || code == "solver_failed") {
    *refusal = {code == "diverged" ? StepStatus::Diverged : StepStatus::SolverFailed, time_s_, text};
    return false;
  }
  latch(code == "stopped" || code == "watchdog" ? StepStatus::Stopped : StepStatus::Disconnected,
        text);
  *refusal = fault_;
  return false;
}

bool RemotePlant::readNumber(const QJsonObject& reply, const char* key, double min, double max,
                             double* out, const char* cmd) const {
  const QJsonValue v = reply.value(key);
  const double d = v.toDouble(std::nan(""));
  if (!v.isDouble() || !std::isfinite(d) || d < min || d > max) {
    latch(StepStatus::Disconnected,
          where() + ": reply to '" + cmd + "' out of range: " + key + " = " +
              (v.isDouble() ? fmt(d) : excerpt(encodeMessage({{key, v}}))) + " is outside [" +
              fmt(min) + ", " + fmt(max) + "]");
    return false;
  }
  *out = d;
  return true;
}

PlantInfo RemotePlant::info() const { return info_; }

void RemotePlant::reset(std::uint64_t seed) {
  if (estop_requested_.load()) latch(StepStatus::Stopped, where() + ": emergency stop");
  QJsonObject reply;
  StepResult refusal;
  if (!request("reset", {{"seed", QString::number(static_cast<qulonglong>(seed))}}, &reply,
               connection_.reset_timeout_s, &refusal))
    return;
  double t = 0.0;
  if (!readNumber(reply, "t", 0.0, 1e12, &t, "reset")) return;
  time_s_ = t;
  u_cmd_ = info_.control_min;
  speed_m_per_s_ = 0.0;
  ready_ = true;
}

StepResult RemotePlant::advance(const Eigen::VectorXd& control, double dt_s) {
  if (!(dt_s >= 0.0) || !std::isfinite(dt_s))
    throw std::invalid_argument("RemotePlant::advance: dt_s must be finite and >= 0");
  if (control.size() != info_.controlCount())
    throw std::invalid_argument("RemotePlant::advance: control has size " +
                                std::to_string(control.size()) + ", expected " +
                                std::to_string(info_.controlCount()));
  if (!control.allFinite()) throw std::invalid_argument("RemotePlant::advance: control is not finite");
  if (estop_requested_.load()) latch(StepStatus::Stopped, where() + ": emergency stop");
  if (!fault_.ok()) return fault_;
  // clamp to the robot's limits, then ramp towards the target at most max_rate_per_s
  const Eigen::VectorXd target = control.cwiseMax(info_.control_min).cwiseMin(info_.control_max);
  const double rate = connection_.max_rate_per_s;
  double left = dt_s;
  for (;;) {
    double chunk = left;
    Eigen::VectorXd next = target;
    const double gap = (target - u_cmd_).cwiseAbs().maxCoeff();
    if (rate > 0.0 && gap > 0.0) {
      chunk = std::min(left, kRampChunk_s);
      const double step = rate * chunk;
      next = u_cmd_ + (target - u_cmd_).cwiseMax(-step).cwiseMin(step);
      // the last ramp chunk ends on the target: hold the rest in one set
      if (gap <= step) next = target;
    }
    QJsonObject reply;
    StepResult refusal;
    if (!request("set", {{"u", toArray(next)}, {"hold_s", chunk}}, &reply,
                 connection_.reply_timeout_s + chunk, &refusal))
      return refusal;
    u_cmd_ = next;
    double t = 0.0, speed = 0.0;
    if (!readNumber(reply, "t", time_s_ - 1e-9, 1e12, &t, "set") ||
        !readNumber(reply, "speed", 0.0, 1e3, &speed, "set"))
      return fault_;
    if (!reply.value("ready").isBool()) {
      latch(StepStatus::Disconnected, where() + ": reply to 'set' has no 'ready' flag");
      return fault_;
    }
    time_s_ = t;
    speed_m_per_s_ = speed;
    ready_ = reply.value("ready").toBool();
    Eigen::VectorXd q;
    if (reply.contains("q") && numbers(reply.value("q"), -1, &q)) q_ = q;
    left -= chunk;
    if (left <= 1e-12 || chunk <= 0.0) break;
  }
  return {StepStatus::Ok, time_s_, ""};
}

Eigen::VectorXd RemotePlant::observe() const {
  if (!fault_.ok()) return last_x_;
  QJsonObject reply;
  StepResult refusal;
  if (!request("read", {}, &reply, connection_.reply_timeout_s, &refusal)) return last_x_;
  Eigen::VectorXd x;
  if (!numbers(reply.value("x"), static_cast<int>(obs_min_.size()), &x)) {
    latch(StepStatus::Disconnected, where() + ": reply to 'read' out of range: 'x' must be " +
                                        std::to_string(obs_min_.size()) + " finite numbers");
    return last_x_;
  }
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (x[i] < obs_min_[i] || x[i] > obs_max_[i]) {
      latch(StepStatus::Disconnected,
            where() + ": reply to 'read' out of range: " + info_.observation_names[i] + " = " +
                fmt(x[i]) + " is outside [" + fmt(obs_min_[i]) + ", " + fmt(obs_max_[i]) + "]");
      return last_x_;
    }
  }
  last_x_ = x;
  return x;
}

double RemotePlant::handSpeed_m_per_s() const { return speed_m_per_s_; }
bool RemotePlant::settleReady() const { return ready_; }
double RemotePlant::time_s() const { return time_s_; }
StepResult RemotePlant::fault() const { return fault_; }

PlantSnapshot RemotePlant::snapshot() const {
  PlantSnapshot s;
  s.time_s = time_s_;
  s.joint_angles_rad = q_;
  s.joint_velocities_rad_per_s = Eigen::VectorXd::Zero(q_.size());
  if (last_x_.size() >= 2) s.hand_m = last_x_.head<2>();
  for (int i = 0; i < info_.controlCount(); ++i) {
    MusclePathSnapshot m;
    m.name = info_.control_names[i];
    m.stimulation = u_cmd_[i];
    m.activation = u_cmd_[i];
    s.muscles.push_back(m);
  }
  return s;
}

std::string RemotePlant::emergencyStop() {
  estop_requested_.store(true);
  try {
    return sendEmergencyStop(connection_);
  } catch (const std::exception& e) {
    return std::string("emergency stop not acknowledged: ") + e.what();
  }
}

std::string sendEmergencyStop(const RobotConnection& connection) {
  std::string error;
  LineSocket socket =
      LineSocket::connectTo(connection.host, connection.port, connection.connect_timeout_s, &error);
  if (!socket.valid()) throw std::runtime_error(addressOf(connection) + ": cannot connect: " + error);
  exchange(socket, connection,
           {{"cmd", "hello"}, {"version", kRobotProtocolVersion}, {"client", "equilibria estop"}}, 1,
           connection.connect_timeout_s);
  const QJsonObject reply =
      exchange(socket, connection, {{"cmd", "stop"}}, 2, connection.reply_timeout_s);
  if (!reply.value("stopped").toBool())
    throw std::runtime_error(addressOf(connection) + ": 'stop' was not confirmed");
  return addressOf(connection) + ": stopped (zero stimulation, latched until a new session)";
}

}  // namespace eq
