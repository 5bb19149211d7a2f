// The messages of the robot protocol (docs/robot-protocol.md): one codec per message, each
// encoded and decoded in one place, used by RobotServer and RemotePlant alike; and the one list
// of refusal codes and refusal texts. JSON through QtCore; the transport is robot_socket.h.
#pragma once

#include <Eigen/Core>
#include <QJsonValue>
#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace eq {

/// Protocol version spoken by this build (the hello's "version").
constexpr int kRobotProtocolVersion = 1;
/// Watchdog a hello may ask for is clamped to [kRobotMinWatchdog_s, the server's maximum].
constexpr double kRobotMinWatchdog_s = 0.05;

// ---- refusal codes ----------------------------------------------------------------------

/// Why a request was refused: the "error" of a refusal. The table below is the one list.
enum class RobotError {
  Malformed,
  UnknownCommand,
  Version,
  BadRequest,
  OutOfRange,
  Busy,
  Stopped,
  Watchdog,
  Diverged,
  SolverFailed
};

/// One row of the list of refusal codes (docs/robot-protocol.md, "Replies", is checked
/// against it by tests/core/plant/test_robot_server.cpp).
struct RobotErrorInfo {
  RobotError error;
  const char* code;     ///< the wire name, "out_of_range"
  const char* meaning;  ///< what the server means by it
};
/// Every refusal code, in the document's order.
const std::vector<RobotErrorInfo>& robotErrors();
/// Wire name of a code ("bad_request").
const char* robotErrorCode(RobotError error);
/// Parses a wire name; false for an unknown one.
bool parseRobotError(const std::string& code, RobotError* error);

/// A refusal: {"ok": false, "error": code, "message": text}.
struct RobotRefusal {
  RobotError error{RobotError::BadRequest};
  std::string message;
  bool operator==(const RobotRefusal& o) const { return error == o.error && message == o.message; }
};

/// The refusal texts, all in one place (robot_protocol.cpp). Numbers as numberText()
/// (core/base/number_text.h).
namespace robot_refusal {
RobotRefusal notJson(const std::string& parser_error);   // malformed
RobotRefusal notAnObject();                              // malformed
RobotRefusal lineTooLong();                              // malformed
RobotRefusal duplicateKey(const std::string& key_path);  // bad_request
RobotRefusal unknownCommand(const std::string& cmd);     // unknown_command
RobotRefusal missingCommand();                           // unknown_command
RobotRefusal missingField(const char* cmd, const char* field, const char* type);
RobotRefusal wrongType(const char* cmd, const std::string& field, const char* type);
RobotRefusal unknownField(const char* cmd, const std::string& field);
RobotRefusal badSeed();                                 // bad_request
RobotRefusal helloFirst();                              // bad_request
RobotRefusal helloTwice();                              // bad_request
RobotRefusal versionNotServed(long long asked);         // version
RobotRefusal wrongControlCount(int expected, int got);  // bad_request
RobotRefusal controlOutOfRange(int index, const std::string& name, double value, double min,
                               double max);                     // out_of_range
RobotRefusal holdOutOfRange(double hold_s, double max_hold_s);  // out_of_range
RobotRefusal busy();                                            // busy
RobotRefusal stopped();                                         // stopped
RobotRefusal watchdogTripped(double watchdog_s);                // watchdog
}  // namespace robot_refusal

// ---- requests ---------------------------------------------------------------------------

/// {"cmd": "hello", "version": 1, "client": "...", "watchdog_s": 1.0}
struct RobotHello {
  long long version{kRobotProtocolVersion};
  std::string client;       ///< optional, "" = not sent
  double watchdog_s{-1.0};  ///< optional, < 0 = not sent (the server's default)
  bool operator==(const RobotHello& o) const {
    return version == o.version && client == o.client && watchdog_s == o.watchdog_s;
  }
};
/// {"cmd": "reset", "seed": "1"}; the seed is sent as a decimal string (64 bits).
struct RobotReset {
  std::uint64_t seed{1};  ///< optional on the wire (default 1)
  bool operator==(const RobotReset& o) const { return seed == o.seed; }
};
/// {"cmd": "set", "u": [...], "hold_s": 0.005}
struct RobotSet {
  Eigen::VectorXd u;  ///< one entry per control (the length is checked by the server)
  double hold_s{0.0};
  bool operator==(const RobotSet& o) const;
};
/// {"cmd": "read"}
struct RobotRead {
  bool operator==(const RobotRead&) const { return true; }
};
/// {"cmd": "status"}
struct RobotStatus {
  bool operator==(const RobotStatus&) const { return true; }
};
/// {"cmd": "stop"}
struct RobotStop {
  bool operator==(const RobotStop&) const { return true; }
};
using RobotRequest =
    std::variant<RobotHello, RobotReset, RobotSet, RobotRead, RobotStatus, RobotStop>;
/// The "cmd" of a request ("hello", ...).
const char* robotCommandName(const RobotRequest& request);

/// One request line (compact JSON, no newline). `id` is any JSON value; undefined = none.
std::string encodeRobotRequest(const RobotRequest& request,
                               const QJsonValue& id = QJsonValue(QJsonValue::Undefined));
/// Decodes a request line. On failure returns false with the refusal; `id` is then the
/// request's id when the line was a JSON object with exactly one "id", undefined otherwise.
/// Refused: not JSON or not an object (malformed), a duplicate key anywhere (bad_request), no
/// or an unknown "cmd" (unknown_command), a missing field, a field of the wrong type or an
/// unknown field (bad_request), a seed that is not a decimal string or an integer below 2^53
/// (bad_request). Values are not range-checked here (the server knows its limits).
bool decodeRobotRequest(const std::string& line, RobotRequest* request, QJsonValue* id,
                        RobotRefusal* refusal);

// ---- replies ----------------------------------------------------------------------------

/// A named quantity with its range: a control with its limits, an observation with the range
/// a correct reading can have.
struct RobotChannel {
  std::string name;
  double min{0.0}, max{1.0};
  bool operator==(const RobotChannel& o) const {
    return name == o.name && min == o.min && max == o.max;
  }
};
struct RobotHelloReply {
  long long version{kRobotProtocolVersion};
  std::string server;  ///< "equilibria robot-server 0.1.0"
  std::string plant;   ///< the served plant kind, "pneumatic_arm"
  std::vector<RobotChannel> controls, observations;
  std::vector<std::pair<int, int>> antagonist_pairs;
  std::vector<int> unpaired;
  bool deterministic{false};
  std::string clock{"simulated"};  ///< "simulated" or "real"
  double watchdog_s{1.0};
  double max_hold_s{10.0};
  bool operator==(const RobotHelloReply& o) const;
};
struct RobotResetReply {
  double t_s{0.0};
  bool operator==(const RobotResetReply& o) const { return t_s == o.t_s; }
};
struct RobotSetReply {
  double t_s{0.0};
  double speed_m_per_s{0.0};
  bool ready{true};
  Eigen::VectorXd q_rad;  ///< optional joint angles; empty = not sent
  bool operator==(const RobotSetReply& o) const;
};
struct RobotReadReply {
  double t_s{0.0};
  Eigen::VectorXd x_m;
  bool operator==(const RobotReadReply& o) const;
};
struct RobotStatusReply {
  double t_s{0.0};
  Eigen::VectorXd u;
  double speed_m_per_s{0.0};
  bool ready{true};
  bool stopped{false};
  bool watchdog_tripped{false};
  bool controller{false};
  double watchdog_s{1.0};
  bool operator==(const RobotStatusReply& o) const;
};
struct RobotStopReply {
  bool stopped{true};
  bool operator==(const RobotStopReply& o) const { return stopped == o.stopped; }
};
using RobotReply = std::variant<RobotHelloReply, RobotResetReply, RobotSetReply, RobotReadReply,
                                RobotStatusReply, RobotStopReply, RobotRefusal>;

/// One reply line (compact JSON, no newline); `id` is echoed when defined. Doubles are written
/// in shortest round-trip form, so they read back exactly.
std::string encodeRobotReply(const RobotReply& reply,
                             const QJsonValue& id = QJsonValue(QJsonValue::Undefined));
/// Decodes the reply to a request of kind `request` (its alternative index picks the reply
/// type: a hello gets a RobotHelloReply or a RobotRefusal, ...). Unknown fields are ignored (a
/// bridge may add its own). False with `error` ("no 'ok' flag", "'t' is not a number", ...)
/// if the line is not such a reply; `id` receives the reply's id (undefined if none).
bool decodeRobotReply(const std::string& line, const RobotRequest& request, RobotReply* reply,
                      QJsonValue* id, std::string* error);

}  // namespace eq
