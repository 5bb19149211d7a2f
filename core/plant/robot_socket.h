// Transport of the robot protocol (docs/robot-protocol.md): newline-terminated lines over TCP.
// POSIX sockets with a deadline on every blocking operation, so nothing here can block for
// ever, and bounded buffers, so no peer can make us grow without limit. No JSON here (that is
// robot_protocol.h). Used by RemotePlant (client) and RobotServer (server) only.
#pragma once

#include <chrono>
#include <cstddef>
#include <string>

namespace eq {

/// Longest accepted line (bytes, without the newline); a longer line is malformed. Enforced
/// while reading: the input buffer never holds more than this plus one receive chunk.
constexpr std::size_t kRobotMaxLineBytes = 1 << 20;
/// Bytes taken from the kernel by one fill() (one recv).
constexpr std::size_t kRobotReceiveChunkBytes = 64 * 1024;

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

  /// Writes `line` plus '\n' completely before `deadline` (after any queued output).
  IoStatus writeLine(const std::string& line, Deadline deadline, std::string* error = nullptr);
  /// Reads the next complete line (without '\n' or '\r') before `deadline`; TooLong for a
  /// line longer than kRobotMaxLineBytes (complete or not).
  IoStatus readLine(std::string* line, Deadline deadline, std::string* error = nullptr);
  /// One non-blocking receive of at most kRobotReceiveChunkBytes into the input buffer: Ok
  /// (data read), WouldBlock, Closed or Error.
  IoStatus fill(std::string* error = nullptr);
  /// Takes the next buffered line: Ok (a line), WouldBlock (no complete line yet) or TooLong
  /// (the next line, complete or not, is longer than kRobotMaxLineBytes).
  IoStatus takeLine(std::string* line);
  /// Bytes received and not yet taken as lines.
  std::size_t bufferedInputBytes() const { return buffer_.size() - taken_; }

  /// Appends `line` plus '\n' to the output queue (non-blocking; see flush()).
  void queueLine(const std::string& line);
  /// Sends as much queued output as the kernel takes now: Ok (all sent), WouldBlock (some
  /// left), Closed or Error.
  IoStatus flush(std::string* error = nullptr);
  /// Bytes queued and not yet sent.
  std::size_t pendingOutputBytes() const { return output_.size() - output_sent_; }

 private:
  int fd_{-1};
  std::string buffer_;
  std::size_t taken_{0};  // bytes of buffer_ already taken as lines
  std::string output_;
  std::size_t output_sent_{0};
};

/// A listening TCP socket (SO_REUSEADDR, backlog SOMAXCONN). Port 0 picks a free port.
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
  /// Accepts one pending connection, or returns an invalid socket if none is pending or the
  /// accept failed; then `error_number` (if given) is errno (EAGAIN: none pending; EMFILE,
  /// ENFILE: out of file descriptors).
  LineSocket acceptOne(int* error_number = nullptr);
  void close();

 private:
  int fd_{-1};
  int port_{0};
};

}  // namespace eq
