#include "core/plant/remote_plant.h"

#include "core/base/number_text.h"

#include <QJsonDocument>
#include <QJsonObject>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace eq {
namespace {

constexpr auto fmt = &numberText;  // the one number format of messages (core/base)

constexpr double kRampChunk_s = 0.01;  // longest hold while a set point is still ramping
constexpr double kFarewell_s = 0.2;    // deadline of the best-effort zero on failure/exit

std::string excerpt(const std::string& line) {
  std::string out;
  for (char c : line.substr(0, 60)) out += (c >= 32 && c < 127) ? c : '?';
  return "'" + out + (line.size() > 60 ? "...'" : "'");
}

std::string addressOf(const RobotConnection& c) {
  return "robot " + c.host + ":" + std::to_string(c.port);
}

void checkSettings(const RobotConnection& c) {
  checkFields(robotConnectionFields(), c, "RobotConnection");
  if (c.host.empty()) throw std::invalid_argument("RobotConnection.host is empty");
}

// one request/reply on a fresh socket (estop); throws with the reason
RobotReply exchange(LineSocket& socket, const RobotConnection& c, const RobotRequest& message,
                    long long id, double timeout_s) {
  const Deadline deadline = deadlineIn(timeout_s);
  std::string error, line;
  const std::string cmd = robotCommandName(message);
  if (socket.writeLine(encodeRobotRequest(message, static_cast<double>(id)), deadline, &error) !=
      IoStatus::Ok)
    throw std::runtime_error(addressOf(c) + ": cannot send '" + cmd + "': " + error);
  if (socket.readLine(&line, deadline, &error) != IoStatus::Ok)
    throw std::runtime_error(addressOf(c) + ": no reply to '" + cmd + "': " + error);
  RobotReply reply;
  QJsonValue reply_id;
  if (!decodeRobotReply(line, message, &reply, &reply_id, &error))
    throw std::runtime_error(addressOf(c) + ": malformed reply to '" + cmd + "': " + error);
  if (const auto* refusal = std::get_if<RobotRefusal>(&reply))
    throw std::runtime_error(addressOf(c) + ": '" + cmd + "' refused: " +
                             robotErrorCode(refusal->error) + ": " + refusal->message);
  return reply;
}

// zero stimulation, as a set request
RobotRequest zeroSet(const PlantInfo& info) { return RobotSet{info.control_min, 0.0}; }

}  // namespace

const std::vector<Field<RobotConnection>>& robotConnectionFields() {
  using C = RobotConnection;
  static const std::vector<Field<C>> table{
      field("port", &C::port, 1, 65535, "", "TCP port of the robot server."),
      field("connect_timeout_s", &C::connect_timeout_s, 0.01, 3600.0, "s",
            "Give up connecting (and on the hello reply) after this."),
      field("reply_timeout_s", &C::reply_timeout_s, 0.01, 3600.0, "s",
            "Give up waiting for a reply this long beyond the requested hold time."),
      field("reset_timeout_s", &C::reset_timeout_s, 0.01, 3600.0, "s",
            "Give up waiting for the reply to a reset after this."),
      field("watchdog_s", &C::watchdog_s, 0.05, 3600.0, "s",
            "The server zeroes the stimulation when no message arrives for this long."),
      field("max_rate_per_s", &C::max_rate_per_s, 0.0, 1e6, "1/s",
            "Limit on how fast any stimulation may change; 0 = no limit."),
  };
  return table;
}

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
  socket_ = LineSocket::connectTo(connection_.host, connection_.port, connection_.connect_timeout_s,
                                  &error);
  if (!socket_.valid()) throw std::runtime_error(where() + ": cannot connect: " + error);
  RobotHello hello;
  hello.client = "equilibria";
  hello.watchdog_s = connection_.watchdog_s;
  RobotReply reply;
  StepResult refusal;
  if (!request(hello, &reply, connection_.connect_timeout_s, &refusal))
    throw std::runtime_error(fault_.ok() ? refusal.message : fault_.message);
  handleHello(std::get<RobotHelloReply>(reply));
}

RemotePlant::~RemotePlant() {
  if (!socket_.valid()) return;
  // leave the robot unstimulated: zero, then close (the server also zeroes on disconnect)
  const std::string zero = encodeRobotRequest(zeroSet(info_), static_cast<double>(next_id_++));
  const Deadline deadline = deadlineIn(kFarewell_s);
  std::string line;
  if (socket_.writeLine(zero, deadline) == IoStatus::Ok) socket_.readLine(&line, deadline);
  socket_.close();
}

std::string RemotePlant::where() const { return addressOf(connection_); }

void RemotePlant::handleHello(const RobotHelloReply& r) {
  // the shape of the reply was checked by its codec; here what this client needs of it
  if (r.version != kRobotProtocolVersion) {
    socket_.close();
    throw std::runtime_error(where() + ": malformed hello reply: version " +
                             std::to_string(r.version) + ", this client speaks " +
                             std::to_string(kRobotProtocolVersion));
  }
  served_kind_ = r.plant.empty() ? "robot" : r.plant;
  info_.kind = "remote";
  const int m = static_cast<int>(r.controls.size());
  info_.control_min.resize(m);
  info_.control_max.resize(m);
  for (int i = 0; i < m; ++i) {
    info_.control_names.push_back(r.controls[i].name);
    info_.control_min[i] = r.controls[i].min;
    info_.control_max[i] = r.controls[i].max;
  }
  const int n = static_cast<int>(r.observations.size());
  obs_min_.resize(n);
  obs_max_.resize(n);
  for (int i = 0; i < n; ++i) {
    info_.observation_names.push_back(r.observations[i].name);
    obs_min_[i] = r.observations[i].min;
    obs_max_[i] = r.observations[i].max;
  }
  info_.antagonist_pairs = r.antagonist_pairs;
  info_.unpaired_controls = r.unpaired;
  info_.has_exact_state = false;
  info_.is_deterministic = r.deterministic;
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
                             ") but the project expects (" + join(connection_.expected_controls) +
                             ")");
  }
  u_cmd_ = info_.control_min;
  last_x_ = Eigen::VectorXd::Zero(n);
}

void RemotePlant::latch(StepStatus status, const std::string& message) const {
  if (fault_.ok()) {
    fault_.status = status;
    fault_.time_s = time_s_;
    fault_.message = message;
  }
  if (!socket_.valid()) return;
  // best effort: zero stimulation, then drop the connection (the server zeroes on close too)
  socket_.writeLine(encodeRobotRequest(zeroSet(info_), static_cast<double>(next_id_++)),
                    deadlineIn(kFarewell_s));
  socket_.close();
}

bool RemotePlant::request(const RobotRequest& message, RobotReply* reply, double timeout_s,
                          StepResult* refusal) const {
  if (!fault_.ok() || !socket_.valid()) {
    if (fault_.ok()) latch(StepStatus::Disconnected, where() + ": not connected");
    *refusal = fault_;
    return false;
  }
  const long long id = next_id_++;
  const Deadline deadline = deadlineIn(timeout_s);
  std::string error, line;
  const std::string what = std::string("'") + robotCommandName(message) + "'";
  // send, then wait for the one reply
  IoStatus s =
      socket_.writeLine(encodeRobotRequest(message, static_cast<double>(id)), deadline, &error);
  if (s == IoStatus::Ok) s = socket_.readLine(&line, deadline, &error);
  if (s == IoStatus::Timeout) {
    latch(StepStatus::Disconnected,
          where() + ": no reply to " + what + " within " + fmt(timeout_s) + " s (robot stalled?)");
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
  // a reply is the reply to this request, with our id
  QJsonValue reply_id;
  if (!decodeRobotReply(line, message, reply, &reply_id, &error)) {
    latch(StepStatus::Disconnected,
          where() + ": malformed reply to " + what + ": " + error + ": " + excerpt(line));
  } else if (!reply_id.isDouble() || reply_id.toDouble() != double(id)) {
    const std::string shown =
        QJsonDocument(QJsonObject{{"id", reply_id}}).toJson(QJsonDocument::Compact).toStdString();
    latch(StepStatus::Disconnected, where() + ": reply to " + what + " has id " + excerpt(shown) +
                                        ", expected " + std::to_string(id));
  }
  if (!fault_.ok()) {
    *refusal = fault_;
    return false;
  }
  const auto* refused = std::get_if<RobotRefusal>(reply);
  if (!refused) return true;
  // a refusal: simulated plant failures are per-step outcomes, the rest end the session
  const std::string text = where() + " refused " + what + ": " + robotErrorCode(refused->error) +
                           ": " + refused->message;
  if (refused->error == RobotError::Diverged || refused->error == RobotError::SolverFailed) {
    *refusal = {
        refused->error == RobotError::Diverged ? StepStatus::Diverged : StepStatus::SolverFailed,
        time_s_, text};
    return false;
  }
  const bool stopped =
      refused->error == RobotError::Stopped || refused->error == RobotError::Watchdog;
  latch(stopped ? StepStatus::Stopped : StepStatus::Disconnected, text);
  *refusal = fault_;
  return false;
}

bool RemotePlant::inRange(const char* cmd, const char* key, double value, double min,
                          double max) const {
  if (value >= min && value <= max) return true;
  latch(StepStatus::Disconnected, where() + ": reply to '" + cmd + "' out of range: " + key +
                                      " = " + fmt(value) + " is outside [" + fmt(min) + ", " +
                                      fmt(max) + "]");
  return false;
}

PlantInfo RemotePlant::info() const { return info_; }

void RemotePlant::reset(std::uint64_t seed) {
  if (estop_requested_.load()) latch(StepStatus::Stopped, where() + ": emergency stop");
  RobotReply reply;
  StepResult refusal;
  if (!request(RobotReset{seed}, &reply, connection_.reset_timeout_s, &refusal)) return;
  const double t = std::get<RobotResetReply>(reply).t_s;
  if (!inRange("reset", "t", t, 0.0, 1e12)) return;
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
  if (!control.allFinite())
    throw std::invalid_argument("RemotePlant::advance: control is not finite");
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
    RobotReply reply;
    StepResult refusal;
    if (!request(RobotSet{next, chunk}, &reply, connection_.reply_timeout_s + chunk, &refusal))
      return refusal;
    u_cmd_ = next;
    const RobotSetReply& r = std::get<RobotSetReply>(reply);
    if (!inRange("set", "t", r.t_s, time_s_ - 1e-9, 1e12) ||
        !inRange("set", "speed", r.speed_m_per_s, 0.0, 1e3))
      return fault_;
    time_s_ = r.t_s;
    speed_m_per_s_ = r.speed_m_per_s;
    ready_ = r.ready;
    if (r.q_rad.size() > 0) q_ = r.q_rad;
    left -= chunk;
    if (left <= 1e-12 || chunk <= 0.0) break;
  }
  return {StepStatus::Ok, time_s_, ""};
}

Eigen::VectorXd RemotePlant::observe() const {
  if (!fault_.ok()) return last_x_;
  RobotReply reply;
  StepResult refusal;
  if (!request(RobotRead{}, &reply, connection_.reply_timeout_s, &refusal)) return last_x_;
  const Eigen::VectorXd x = std::get<RobotReadReply>(reply).x_m;
  if (x.size() != obs_min_.size()) {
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
  if (!socket.valid())
    throw std::runtime_error(addressOf(connection) + ": cannot connect: " + error);
  RobotHello hello;
  hello.client = "equilibria estop";
  exchange(socket, connection, hello, 1, connection.connect_timeout_s);
  const RobotReply reply = exchange(socket, connection, RobotStop{}, 2, connection.reply_timeout_s);
  if (!std::get<RobotStopReply>(reply).stopped)
    throw std::runtime_error(addressOf(connection) + ": 'stop' was not confirmed");
  return addressOf(connection) + ": stopped (zero stimulation, latched until a new session)";
}

}  // namespace eq
