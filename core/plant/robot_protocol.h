// Transport of the robot protocol (docs/robot-protocol.md): one JSON object per line over TCP.
// POSIX sockets with a deadline on every operation, so nothing here can block for ever; JSON
// through QtCore. Used by RemotePlant (client) and RobotServer (server) only.
#pragma once

#include <QJsonObject>
#include <chrono>
#include <string>

namespace eq {

/// Protocol version spoken by this build (the hello's "version").
constexpr int kRobotProtocolVersion = 1;
/// Longest accepted line (bytes, without the newline); longer input is malformed.
constexpr std::size_t kRobotMaxLineBytes = 1 << 20;

/// Outcome of a socket operation.
enum class IoStatus { Ok, Timeout, Closed, Error, TooLong, WouldBlock };
const char* ioStatusName(IoStatus s);

/// A deadline on the monotonic clock.
using Deadline = std::chrono::steady_clock::time_point;
Deadline deadlineIn(double seconds);

/// A connected, non-blocking TCP socket that sends and receives newline-terminated lines.
/// Move-only; closes its descriptor on destruction. Not thread-safe.
class LineSocket {
 public:
  LineSocket() = default;
  /// Adopts a connected descriptor (made non-blocking, TCP_NODELAY).
  explicit LineSocket(int fd);
  ~LineSocket();
  LineSocket(LineSocket&& o) noexcept;
  LineSocket& operator=(LineSocket&& o) noexcept;
  LineSocket(const LineSocket&) = delete;
  LineSocket& operator=(const LineSocket&) = delete;

  /// Connects to host:port within `timeout_s`. On failure returns an invalid socket and sets
  /// `error` ("connection refused", "timed out after 5 s", "unknown host", ...).
  static LineSocket connectTo(const std::string& host, int port, double timeout_s,
                              std::string* error);

  bool valid() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  void close();

  /// Writes `line` plus '\n' completely before `deadline`.
  IoStatus writeLine(const std::string& line, Deadline deadline, std::string* error = nullptr);
  /// Reads the next complete line (without '\n' or '\r') before `deadline`.
  IoStatus readLine(std::string* line, Deadline deadline, std::string* error = nullptr);
  /// One non-blocking receive into the buffer: Ok (data read), WouldBlock, Closed or Error.
  IoStatus fill(std::string* error = nullptr);
  /// Takes a complete buffered line if there is one.
  bool takeLine(std::string* line);
  /// True when the buffer holds more than kRobotMaxLineBytes without a newline.
  bool overflowing() const;

 private:
  int fd_{-1};
  std::string buffer_;
};

/// A listening TCP socket (SO_REUSEADDR). Port 0 picks a free port.
class ListenSocket {
 public:
  ListenSocket() = default;
  ~ListenSocket();
  ListenSocket(const ListenSocket&) = delete;
  ListenSocket& operator=(const ListenSocket&) = delete;
  /// Binds and listens; throws std::runtime_error naming host:port and the reason.
  void listenOn(const std::string& host, int port);
  /// The bound port (after listenOn).
  int port() const { return port_; }
  int fd() const { return fd_; }
  /// Accepts one pending connection, or returns an invalid socket if none is pending.
  LineSocket acceptOne();
  void close();

 private:
  int fd_{-1};
  int port_{0};
};

/// One protocol message as a line (compact JSON, no newline). Doubles round-trip exactly.
std::string encodeMessage(const QJsonObject& message);
/// Parses a line; false (with `error`) unless it is one JSON object.
bool decodeMessage(const std::string& line, QJsonObject* message, std::string* error);

}  // namespace eq
