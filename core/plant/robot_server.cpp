#include "core/plant/robot_server.h"

#include "core/base/number_text.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <poll.h>
#include <stdexcept>

#ifndef EQ_VERSION
#define EQ_VERSION "unknown"
#endif

namespace eq {
namespace {

constexpr auto fmt = &numberText;  // the one number format of messages (core/base)

constexpr int kPollMs = 20;        // longest sleep of the loop (stop flag, timeouts)
constexpr int kLinesPerTurn = 16;  // lines answered per client and turn of the loop ...
constexpr std::size_t kBytesPerTurn = 64 * 1024;  // ... and bytes of them
constexpr int kAcceptsPerTurn = 16;
constexpr double kClosingGrace_s = 1.0;  // how long a refused client may take to read why

double secondsBetween(std::chrono::steady_clock::time_point a,
                      std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

std::string robotServerName() { return std::string("equilibria robot-server ") + EQ_VERSION; }

RobotFault parseRobotFault(const std::string& text) {
  const std::size_t at = text.find('@');
  const std::string kind = text.substr(0, at);
  RobotFault f;
  if (kind == "garble")
    f.kind = RobotFault::Kind::Garble;
  else if (kind == "out-of-range")
    f.kind = RobotFault::Kind::OutOfRange;
  else if (kind == "stall")
    f.kind = RobotFault::Kind::Stall;
  else if (kind == "die")
    f.kind = RobotFault::Kind::Die;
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
  last_message_ = Clock::now();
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
  // --once ends with the first controller's connection, also when a stop took its control
  if (c.accepted_seq == first_controller_seq_) controller_left_ = true;
  log("client " + std::to_string(c.accepted_seq) + " disconnected (" + why + ")");
  clients_.erase(clients_.begin() + static_cast<long>(index));
}

void RobotServer::acceptNew() {
  for (int k = 0; k < kAcceptsPerTurn; ++k) {
    int error_number = 0;
    LineSocket s = listener_.acceptOne(&error_number);
    if (!s.valid()) {
      // out of descriptors the pending connection stays pending and the listener readable:
      // stop polling it for a while instead of spinning
      if (error_number == EMFILE || error_number == ENFILE || error_number == ENOBUFS ||
          error_number == ENOMEM) {
        accept_paused_until_ =
            Clock::now() + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(options_.accept_backoff_s));
        log(std::string("cannot accept (") + std::strerror(error_number) + "): not accepting for " +
            fmt(options_.accept_backoff_s) + " s");
      }
      return;
    }
    if (static_cast<int>(clients_.size()) >= options_.max_clients) {
      log("connection closed at once: " + std::to_string(clients_.size()) +
          " clients already (max_clients)");
      continue;  // `s` closes here
    }
    Client c;
    c.socket = std::move(s);
    c.accepted_seq = ++accept_seq_;
    c.connected_at = Clock::now();
    c.watchdog_s = options_.default_watchdog_s;
    log("client " + std::to_string(c.accepted_seq) + " connected");
    clients_.push_back(std::move(c));
  }
}

bool RobotServer::readsFrom(const Client& c) const {
  // back-pressure: a client that does not read its replies is not read from either
  return !c.closing && c.socket.pendingOutputBytes() <= options_.max_pending_output_bytes;
}

int RobotServer::pollTimeout_ms() const {
  for (const Client& c : clients_)
    if (c.more_lines && readsFrom(c)) return 0;  // lines left over from the last turn
  // wake up in time for the watchdog
  double ms = kPollMs;
  if (controller_seq_ >= 0 && !watchdog_tripped_)
    ms = std::min(ms, 1000.0 * (watchdog_s_ - secondsBetween(last_message_, Clock::now())));
  return std::max(0, static_cast<int>(std::ceil(ms)));
}

void RobotServer::serveClient(Client& c, short revents, bool* die) {
  std::string error;
  // send what is queued; a client that does not read keeps its replies here (bounded)
  if (c.socket.pendingOutputBytes() > 0) {
    const IoStatus st = c.socket.flush(&error);
    if (st == IoStatus::Closed || st == IoStatus::Error) {
      c.drop_reason = error;
      return;
    }
  }
  if (c.closing) {
    if (c.socket.pendingOutputBytes() == 0 ||
        secondsBetween(c.closing_since, Clock::now()) > kClosingGrace_s)
      c.drop_reason = "line too long";
    return;
  }
  if (!readsFrom(c)) return;
  // read one chunk, unless complete lines are still waiting: the input buffer then holds at
  // most one line under the limit plus one chunk
  if (!c.peer_closed && !c.more_lines && (revents & (POLLIN | POLLHUP | POLLERR))) {
    const IoStatus st = c.socket.fill(&error);
    if (st == IoStatus::Closed || st == IoStatus::Error) {
      c.peer_closed = true;  // answer what it sent before closing, then drop it
      c.peer_closed_reason = error.empty() ? "closed" : error;
    }
  }
  // answer complete lines, a bounded number per turn
  c.more_lines = false;
  std::size_t bytes = 0;
  std::string line;
  for (int lines = 0;; ++lines) {
    if (lines >= kLinesPerTurn || bytes >= kBytesPerTurn ||
        c.socket.pendingOutputBytes() > options_.max_pending_output_bytes) {
      c.more_lines = true;
      break;
    }
    const IoStatus t = c.socket.takeLine(&line);
    if (t == IoStatus::WouldBlock) break;
    if (t == IoStatus::TooLong) {
      c.socket.queueLine(encodeRobotReply(robot_refusal::lineTooLong()));
      c.closing = true;
      c.closing_since = Clock::now();
      break;
    }
    bytes += line.size() + 1;
    if (isController(c)) last_message_ = Clock::now();
    const std::string reply = handle(c, line, die);
    if (*die) return;
    // the watchdog counts from the reply: a long hold is not silence
    if (isController(c)) last_message_ = Clock::now();
    if (!reply.empty()) c.socket.queueLine(reply);
  }
  if (c.socket.pendingOutputBytes() > 0) {
    const IoStatus st = c.socket.flush(&error);
    if (st == IoStatus::Closed || st == IoStatus::Error) c.drop_reason = error;
  }
  // a closed peer is dropped once every complete line it sent has been answered
  if (c.peer_closed && !c.more_lines && c.drop_reason.empty()) c.drop_reason = c.peer_closed_reason;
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
    if (options_.once && controller_left_) {
      log("the controlling client has left; --once: exiting");
      return finish(true);
    }
    // wait for a connection, data, room to send, or the next timeout
    const bool accepting = Clock::now() >= accept_paused_until_;
    std::vector<pollfd> fds;
    fds.push_back({accepting ? listener_.fd() : -1, POLLIN, 0});
    for (const Client& c : clients_) {
      short events = readsFrom(c) && !c.peer_closed ? POLLIN : 0;
      if (c.socket.pendingOutputBytes() > 0) events |= POLLOUT;
      fds.push_back({c.socket.fd(), events, 0});
    }
    ::poll(fds.data(), fds.size(), pollTimeout_ms());
    // the controlling client first, then the others in the order they connected
    std::vector<std::size_t> order;
    for (std::size_t i = 0; i < clients_.size(); ++i)
      if (isController(clients_[i]))
        order.insert(order.begin(), i);
      else
        order.push_back(i);
    for (std::size_t i : order) {
      bool die = false;
      serveClient(clients_[i], fds[i + 1].revents, &die);
      if (die) {
        log("injected fault: die at request " + std::to_string(requests_));
        return finish(false);
      }
    }
    if (fds[0].revents & POLLIN) acceptNew();
    // drop closed connections and those that never said hello
    const Clock::time_point now = Clock::now();
    for (std::size_t i = clients_.size(); i-- > 0;) {
      Client& c = clients_[i];
      if (!c.said_hello && c.drop_reason.empty() &&
          secondsBetween(c.connected_at, now) > options_.hello_timeout_s)
        c.drop_reason = "no hello within " + fmt(options_.hello_timeout_s) + " s";
      if (!c.drop_reason.empty()) dropClient(i, c.drop_reason);
    }
    // watchdog: a controller that went quiet while the body is stimulated
    if (controller_seq_ >= 0 && !watchdog_tripped_ &&
        (u_ - info_.control_min).cwiseAbs().maxCoeff() > 0.0 &&
        secondsBetween(last_message_, Clock::now()) > watchdog_s_) {
      watchdog_tripped_ = true;
      zeroStimulation("watchdog: no message from the controlling client for " + fmt(watchdog_s_) +
                      " s");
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
  RobotRequest request;
  QJsonValue id;
  RobotRefusal refusal;
  RobotReply reply = decodeRobotRequest(line, &request, &id, &refusal) ? dispatch(client, request)
                                                                       : RobotReply(refusal);
  // out-of-range: the first read at or after request N reports the hand 1000 m away
  auto* reading = std::get_if<RobotReadReply>(&reply);
  if (fault_now && f.kind == RobotFault::Kind::OutOfRange && reading && !fault_done_) {
    fault_done_ = true;
    log("injected fault: out-of-range reading at request " + std::to_string(requests_));
    reading->x_m.setConstant(1000.0);
  }
  return encodeRobotReply(reply, id);
}

RobotReply RobotServer::dispatch(Client& client, const RobotRequest& request) {
  if (const auto* hello = std::get_if<RobotHello>(&request)) return helloReply(client, *hello);
  if (!client.said_hello) return robot_refusal::helloFirst();
  if (std::holds_alternative<RobotStatus>(request)) {
    RobotStatusReply r;
    r.t_s = plant_.time_s();
    r.u = u_;
    r.speed_m_per_s = plant_.handSpeed_m_per_s();
    r.ready = plant_.settleReady();
    r.stopped = stopped_ || client.stopped;
    r.watchdog_tripped = watchdog_tripped_;
    r.controller = isController(client);
    r.watchdog_s = client.watchdog_s;
    return r;
  }
  if (std::holds_alternative<RobotRead>(request)) {
    RobotReadReply r;
    r.x_m = plant_.observe();
    r.t_s = plant_.time_s();
    return r;
  }
  if (std::holds_alternative<RobotStop>(request)) return stopReply(client);
  if (const auto* reset = std::get_if<RobotReset>(&request)) return resetReply(client, *reset);
  return setReply(client, std::get<RobotSet>(request));
}

RobotReply RobotServer::helloReply(Client& client, const RobotHello& hello) {
  if (client.said_hello) return robot_refusal::helloTwice();
  if (hello.version != kRobotProtocolVersion) return robot_refusal::versionNotServed(hello.version);
  client.said_hello = true;
  // this connection's watchdog, in force while it controls the robot
  client.watchdog_s =
      std::clamp(hello.watchdog_s < 0.0 ? options_.default_watchdog_s : hello.watchdog_s,
                 kRobotMinWatchdog_s, options_.max_watchdog_s);
  RobotHelloReply r;
  r.server = robotServerName();
  r.plant = info_.kind;
  for (int i = 0; i < info_.controlCount(); ++i)
    r.controls.push_back({info_.control_names[i], info_.control_min[i], info_.control_max[i]});
  for (const std::string& name : info_.observation_names)
    r.observations.push_back({name, -options_.observation_limit_m, options_.observation_limit_m});
  r.antagonist_pairs = info_.antagonist_pairs;
  r.unpaired = info_.unpaired_controls;
  r.deterministic = info_.is_deterministic;
  r.clock = "simulated";
  r.watchdog_s = client.watchdog_s;
  r.max_hold_s = options_.max_hold_s;
  return r;
}

RobotReply RobotServer::stopReply(Client& client) {
  stopped_ = true;
  for (Client& c : clients_) c.stopped = true;
  // the stopped controller can no longer move the robot, so it no longer controls it: a new
  // session may take control (and so release the stop)
  controller_seq_ = -1;
  zeroStimulation("emergency stop from client " + std::to_string(client.accepted_seq));
  log("EMERGENCY STOP (client " + std::to_string(client.accepted_seq) + ")");
  return RobotStopReply{true};
}

RobotReply RobotServer::resetReply(Client& client, const RobotReset& reset) {
  RobotRefusal refusal;
  if (!takeControl(client, &refusal)) return refusal;
  plant_.reset(reset.seed);
  u_ = info_.control_min;
  watchdog_tripped_ = false;
  return RobotResetReply{plant_.time_s()};
}

bool RobotServer::takeControl(Client& client, RobotRefusal* refusal) {
  if (client.stopped) {
    *refusal = robot_refusal::stopped();
    return false;
  }
  if (controller_seq_ >= 0 && !isController(client)) {
    *refusal = robot_refusal::busy();
    return false;
  }
  if (isController(client)) return true;
  // a connection opened after an emergency stop that takes control is a deliberate restart
  if (stopped_) {
    stopped_ = false;
    log("emergency stop released by a new session (client " + std::to_string(client.accepted_seq) +
        ")");
  }
  controller_seq_ = client.accepted_seq;
  if (first_controller_seq_ < 0) first_controller_seq_ = client.accepted_seq;
  watchdog_s_ = client.watchdog_s;
  last_message_ = Clock::now();
  log("client " + std::to_string(client.accepted_seq) + " controls the plant (watchdog " +
      fmt(watchdog_s_) + " s)");
  return true;
}

RobotReply RobotServer::setReply(Client& client, const RobotSet& set) {
  RobotRefusal refusal;
  if (!takeControl(client, &refusal)) return refusal;
  if (watchdog_tripped_) return robot_refusal::watchdogTripped(watchdog_s_);
  // u: one entry per control, inside the limits (refused, never clamped)
  const int m = info_.controlCount();
  if (set.u.size() != m) return robot_refusal::wrongControlCount(m, static_cast<int>(set.u.size()));
  for (int i = 0; i < m; ++i)
    if (!(set.u[i] >= info_.control_min[i] && set.u[i] <= info_.control_max[i]))
      return robot_refusal::controlOutOfRange(i, info_.control_names[i], set.u[i],
                                              info_.control_min[i], info_.control_max[i]);
  if (!(set.hold_s >= 0.0 && set.hold_s <= options_.max_hold_s))
    return robot_refusal::holdOutOfRange(set.hold_s, options_.max_hold_s);
  u_ = set.u;
  if (set.hold_s > 0.0) {  // a zero hold only records the set point (time passes only in holds)
    const StepResult r = plant_.advance(set.u, set.hold_s);
    if (!r.ok()) {
      return RobotRefusal{
          r.status == StepStatus::Diverged ? RobotError::Diverged : RobotError::SolverFailed,
          r.message};
    }
  }
  RobotSetReply reply;
  reply.t_s = plant_.time_s();
  reply.speed_m_per_s = plant_.handSpeed_m_per_s();
  reply.ready = plant_.settleReady();
  const PlantSnapshot snap = plant_.snapshot();
  if (snap.joint_angles_rad.size() > 0) reply.q_rad = snap.joint_angles_rad;
  return reply;
}

}  // namespace eq
