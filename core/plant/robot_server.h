// The reference robot server: serves any Plant over the robot protocol (docs/robot-protocol.md),
// a hardware-in-the-loop stand-in and the model for bridges to real robots. Server-side safety:
// limits checked, watchdog, zero stimulation on disconnect, a latched emergency stop.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "core/plant/plant.h"
#include "core/plant/robot_protocol.h"
#include "core/plant/robot_socket.h"

namespace eq {

/// A deliberate failure, to test what a client does (robot-server --inject-fault KIND@N).
struct RobotFault {
  enum class Kind { None, Garble, OutOfRange, Stall, Die };
  Kind kind{Kind::None};
  int at_request{0};  ///< the fault happens at the N-th request (1-based, all connections)
};

/// Parses "garble@N", "out-of-range@N", "stall@N" or "die@N". Throws std::invalid_argument.
RobotFault parseRobotFault(const std::string& text);

/// The server's name and version in the hello reply ("equilibria robot-server 0.1.0").
std::string robotServerName();

struct RobotServerOptions {
  std::string host{"127.0.0.1"};    ///< address to listen on ("0.0.0.0": every interface)
  int port{7130};                   ///< 0 = any free port (see RobotServer::port())
  bool once{false};                 ///< stop serving when the first controlling client leaves
  double default_watchdog_s{1.0};   ///< watchdog when the client asks for none [s]
  double max_watchdog_s{10.0};      ///< longest watchdog a client may ask for [s]
  double max_hold_s{10.0};          ///< longest hold of one `set` [s]
  double observation_limit_m{2.0};  ///< announced range of a correct reading: [-limit, limit]
  /// A connection that has not said hello this long after connecting is closed [s].
  double hello_timeout_s{10.0};
  /// More connections than this at once are closed as soon as they are accepted.
  int max_clients{64};
  /// A client with more unsent reply bytes than this is not read from until it reads them
  /// (its requests wait in the kernel; the client blocks, the server does not).
  std::size_t max_pending_output_bytes{256 * 1024};
  /// After an accept fails for want of file descriptors, new connections wait this long [s].
  double accept_backoff_s{0.1};
  RobotFault fault;
  std::function<void(const std::string&)> log;  ///< one line per event (default: none)
};

/// Serves one plant to any number of connections; one of them (the first to send reset or set)
/// controls it. Single-threaded: serve() runs the poll loop on the calling thread. Every
/// buffer is bounded (input: one line of kRobotMaxLineBytes plus a receive chunk; output:
/// max_pending_output_bytes plus one reply), and each turn of the loop serves the controlling
/// client first and every other client a bounded amount, so no client can delay the
/// controller's replies or the watchdog by more than a turn.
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
  using Clock = std::chrono::steady_clock;
  struct Client {
    LineSocket socket;
    long long accepted_seq{0};
    Clock::time_point connected_at;
    bool said_hello{false};
    double watchdog_s{1.0};  // from its hello (clamped); applies while it controls
    bool stopped{false};     // open at an emergency stop: reset and set refused for good
    bool stalled{false};     // fault injection: never answers again
    bool closing{false};     // refused a too-long line: closed once the refusal is sent
    Clock::time_point closing_since;
    bool more_lines{false};   // complete lines left over when its turn ended
    bool peer_closed{false};  // the peer has closed; its buffered lines are still answered
    std::string peer_closed_reason;
    std::string drop_reason;  // set when the connection is to be dropped
  };
  void acceptNew();
  // one turn of a client: send queued replies, read one chunk, answer a bounded number of lines
  void serveClient(Client& client, short revents, bool* die);
  bool readsFrom(const Client& c) const;
  int pollTimeout_ms() const;
  // returns the reply line, or empty for no reply (stall)
  std::string handle(Client& client, const std::string& line, bool* die);
  RobotReply dispatch(Client& client, const RobotRequest& request);
  RobotReply helloReply(Client& client, const RobotHello& hello);
  RobotReply setReply(Client& client, const RobotSet& set);
  RobotReply resetReply(Client& client, const RobotReset& reset);
  RobotReply stopReply(Client& client);
  bool takeControl(Client& client, RobotRefusal* refusal);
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
  long long controller_seq_{-1};        // accepted_seq of the controlling client, -1 = none
  long long first_controller_seq_{-1};  // the first client that took control
  bool controller_left_{false};         // that client has disconnected (--once)
  long long requests_{0};
  bool fault_done_{false};  // the one-shot out-of-range fault has fired
  Eigen::VectorXd u_;
  Clock::time_point last_message_;  // last line from the controlling client
  Clock::time_point accept_paused_until_;
};

}  // namespace eq
