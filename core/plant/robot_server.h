// The reference robot server: serves any Plant over the robot protocol (docs/robot-protocol.md),
// a hardware-in-the-loop stand-in and the model for bridges to real robots. Server-side safety:
// limits checked, watchdog, zero stimulation on disconnect, a latched emergency stop.
#pragma once

#include <QJsonObject>
#include <atomic>
#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "core/plant/plant.h"
#include "core/plant/robot_protocol.h"

namespace eq {

/// A deliberate failure, to test what a client does (robot-server --inject-fault KIND@N).
struct RobotFault {
  enum class Kind { None, Garble, OutOfRange, Stall, Die };
  Kind kind{Kind::None};
  int at_request{0};  ///< the fault happens at the N-th request (1-based, all connections)
};

/// Parses "garble@N", "out-of-range@N", "stall@N" or "die@N". Throws std::invalid_argument.
RobotFault parseRobotFault(const std::string& text);

struct RobotServerOptions {
  std::string host{"127.0.0.1"};  ///< address to listen on ("0.0.0.0": every interface)
  int port{7130};                 ///< 0 = any free port (see RobotServer::port())
  bool once{false};               ///< stop serving when the first controlling client leaves
  double default_watchdog_s{1.0}; ///< watchdog when the client asks for none [s]
  double max_watchdog_s{10.0};    ///< longest watchdog a client may ask for [s]
  double max_hold_s{10.0};        ///< longest hold of one `set` [s]
  double observation_limit_m{2.0};  ///< announced range of a correct reading: [-limit, limit]
  RobotFault fault;
  std::function<void(const std::string&)> log;  ///< one line per event (default: none)
};

/// Serves one plant to any number of connections; one of them (the first to send reset or set)
/// controls it. Single-threaded: serve() runs the poll loop on the calling thread.
class RobotServer {
 public:
  /// The plant must outlive the server. Does not listen yet.
  RobotServer(Plant& plant, RobotServerOptions options);
  ~RobotServer();
  RobotServer(const RobotServer&) = delete;
  RobotServer& operator=(const RobotServer&) = delete;

  /// Binds and listens; returns the port. Throws std::runtime_error naming host:port.
  int listen();
  int port() const { return listener_.port(); }
  /// Serves until `stop` becomes true (checked every 20 ms), or with options.once until the
  /// first controlling client has disconnected, or until an injected `die` fault. Returns
  /// true unless it ended by the `die` fault.
  bool serve(const std::atomic<bool>& stop);

 private:
  struct Client {
    LineSocket socket;
    long long accepted_seq{0};
    bool said_hello{false};
    bool stopped{false};  // open at an emergency stop: refused for good
    bool stalled{false};  // fault injection: never answers again
  };
  // returns the reply line, or empty for no reply (stall)
  std::string handle(Client& client, const std::string& line, bool* die);
  QJsonObject dispatch(Client& client, const QJsonObject& request);
  QJsonObject helloReply(Client& client, const QJsonObject& request);
  QJsonObject setReply(Client& client, const QJsonObject& request);
  bool takeControl(Client& client, QJsonObject* refusal);
  void zeroStimulation(const std::string& why);
  void dropClient(std::size_t index, const std::string& why);
  bool isController(const Client& c) const { return controller_seq_ == c.accepted_seq; }
  void log(const std::string& line) const;

  Plant& plant_;
  RobotServerOptions options_;
  PlantInfo info_;
  ListenSocket listener_;
  std::vector<Client> clients_;
  long long accept_seq_{0};
  bool stopped_{false};
  bool watchdog_tripped_{false};
  double watchdog_s_{1.0};
  long long controller_seq_{-1};   // accepted_seq of the controlling client, -1 = none
  bool had_controller_{false};
  long long requests_{0};
  bool fault_done_{false};         // the one-shot out-of-range fault has fired
  Eigen::VectorXd u_;
  std::chrono::steady_clock::time_point last_message_;
};

}  // namespace eq
