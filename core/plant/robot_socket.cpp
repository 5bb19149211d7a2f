#include "core/plant/robot_socket.h"

#include <arpa/inet.h>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdexcept>
#include <sys/socket.h>
#include <unistd.h>

namespace eq {
namespace {

void setError(std::string* error, const std::string& text) {
  if (error) *error = text;
}

std::string errnoText() { return std::strerror(errno); }

void makeNonBlocking(int fd) {
  const int flags = fcntl(fd, F_GETFL, 0);
  fcntl(fd, F_SETFL, flags | O_NONBLOCK);
  const int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
}

// milliseconds left until the deadline, at least 0, at most ~24 days (poll's int)
int msLeft(Deadline deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                        deadline - std::chrono::steady_clock::now())
                        .count();
  if (left <= 0) return 0;
  return left > 2000000000 ? 2000000000 : static_cast<int>(left);
}

// waits for `events` on fd until the deadline: Ok, Timeout or Error
IoStatus waitFor(int fd, short events, Deadline deadline, std::string* error) {
  for (;;) {
    pollfd p{fd, events, 0};
    const int ms = msLeft(deadline);
    const int r = ::poll(&p, 1, ms);
    if (r > 0) return IoStatus::Ok;  // readable/writable, or an error the next call reports
    if (r == 0) return IoStatus::Timeout;
    if (errno == EINTR) continue;
    setError(error, "poll: " + errnoText());
    return IoStatus::Error;
  }
}

}  // namespace

const char* ioStatusName(IoStatus s) {
  switch (s) {
    case IoStatus::Ok:
      return "ok";
    case IoStatus::Timeout:
      return "timeout";
    case IoStatus::Closed:
      return "closed";
    case IoStatus::Error:
      return "error";
    case IoStatus::TooLong:
      return "line too long";
    case IoStatus::WouldBlock:
      return "would block";
  }
  return "unknown";
}

Deadline deadlineIn(double seconds) {
  if (!(seconds < 1e6)) seconds = 1e6;  // also catches NaN
  if (seconds < 0) seconds = 0;
  return std::chrono::steady_clock::now() +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
             std::chrono::duration<double>(seconds));
}

LineSocket::LineSocket(int fd) : fd_(fd) {
  if (fd_ >= 0) makeNonBlocking(fd_);
}

LineSocket::~LineSocket() { close(); }

LineSocket::LineSocket(LineSocket&& o) noexcept
    : fd_(o.fd_),
      buffer_(std::move(o.buffer_)),
      taken_(o.taken_),
      output_(std::move(o.output_)),
      output_sent_(o.output_sent_) {
  o.fd_ = -1;
  o.output_sent_ = 0;
}

LineSocket& LineSocket::operator=(LineSocket&& o) noexcept {
  if (this != &o) {
    close();
    fd_ = o.fd_;
    buffer_ = std::move(o.buffer_);
    taken_ = o.taken_;
    output_ = std::move(o.output_);
    output_sent_ = o.output_sent_;
    o.fd_ = -1;
    o.output_sent_ = 0;
  }
  return *this;
}

void LineSocket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  buffer_.clear();
  taken_ = 0;
  output_.clear();
  output_sent_ = 0;
}

LineSocket LineSocket::connectTo(const std::string& host, int port, double timeout_s,
                                 std::string* error) {
  // resolve (numeric addresses never block; names use the system resolver)
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  const int rc = ::getaddrinfo(host.c_str(), service.c_str(), &hints, &found);
  if (rc != 0 || !found) {
    setError(error, "unknown host '" + host + "' (" + gai_strerror(rc) + ")");
    return {};
  }
  const Deadline deadline = deadlineIn(timeout_s);
  std::string last = "no address";
  for (addrinfo* a = found; a; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) {
      last = "socket: " + errnoText();
      continue;
    }
    LineSocket s(fd);
    // non-blocking connect, then wait for writability with the deadline
    if (::connect(fd, a->ai_addr, a->ai_addrlen) == 0) {
      ::freeaddrinfo(found);
      return s;
    }
    if (errno != EINPROGRESS) {
      last = errnoText();
      continue;
    }
    const IoStatus w = waitFor(fd, POLLOUT, deadline, &last);
    if (w == IoStatus::Timeout) {
      last = "timed out after " + std::to_string(timeout_s) + " s";
      continue;
    }
    int so_error = 0;
    socklen_t len = sizeof so_error;
    if (w == IoStatus::Ok && ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &so_error, &len) == 0 &&
        so_error == 0) {
      ::freeaddrinfo(found);
      return s;
    }
    if (so_error != 0) last = std::strerror(so_error);
  }
  ::freeaddrinfo(found);
  setError(error, last);
  return {};
}

IoStatus LineSocket::writeLine(const std::string& line, Deadline deadline, std::string* error) {
  if (fd_ < 0) {
    setError(error, "not connected");
    return IoStatus::Closed;
  }
  queueLine(line);
  for (;;) {
    const IoStatus s = flush(error);
    if (s != IoStatus::WouldBlock) return s;
    const IoStatus w = waitFor(fd_, POLLOUT, deadline, error);
    if (w == IoStatus::Timeout) {
      setError(error, "send timed out");
      return w;
    }
    if (w != IoStatus::Ok) return w;
  }
}

void LineSocket::queueLine(const std::string& line) {
  // drop what was sent before appending, so the queue holds only unsent bytes
  if (output_sent_ > 0) {
    output_.erase(0, output_sent_);
    output_sent_ = 0;
  }
  output_ += line;
  output_ += '\n';
}

IoStatus LineSocket::flush(std::string* error) {
  if (fd_ < 0) {
    setError(error, "not connected");
    return IoStatus::Closed;
  }
  while (output_sent_ < output_.size()) {
    const ssize_t n =
        ::send(fd_, output_.data() + output_sent_, output_.size() - output_sent_, MSG_NOSIGNAL);
    if (n > 0) {
      output_sent_ += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return IoStatus::WouldBlock;
    const bool closed = errno == EPIPE || errno == ECONNRESET;
    setError(error, closed ? "connection closed by the peer" : "send: " + errnoText());
    return closed ? IoStatus::Closed : IoStatus::Error;
  }
  output_.clear();
  output_sent_ = 0;
  return IoStatus::Ok;
}

IoStatus LineSocket::fill(std::string* error) {
  if (fd_ < 0) {
    setError(error, "not connected");
    return IoStatus::Closed;
  }
  char chunk[kRobotReceiveChunkBytes];
  for (;;) {
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
    if (n > 0) {
      buffer_.erase(0, taken_);
      taken_ = 0;
      buffer_.append(chunk, static_cast<std::size_t>(n));
      return IoStatus::Ok;
    }
    if (n == 0) {
      setError(error, "connection closed by the peer");
      return IoStatus::Closed;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return IoStatus::WouldBlock;
    setError(error, errno == ECONNRESET ? "connection reset by the peer" : "recv: " + errnoText());
    return errno == ECONNRESET ? IoStatus::Closed : IoStatus::Error;
  }
}

IoStatus LineSocket::takeLine(std::string* line) {
  // lines are taken from an offset (erasing each from the front would be quadratic in the
  // number of pipelined lines); the taken prefix is dropped at the next fill()
  const std::size_t nl = buffer_.find('\n', taken_);
  // the limit holds for complete lines too, and for a line still arriving
  if (nl == std::string::npos)
    return buffer_.size() - taken_ > kRobotMaxLineBytes ? IoStatus::TooLong : IoStatus::WouldBlock;
  const std::size_t end = nl > taken_ && buffer_[nl - 1] == '\r' ? nl - 1 : nl;
  if (end - taken_ > kRobotMaxLineBytes) return IoStatus::TooLong;
  line->assign(buffer_, taken_, end - taken_);
  taken_ = nl + 1;
  return IoStatus::Ok;
}

IoStatus LineSocket::readLine(std::string* line, Deadline deadline, std::string* error) {
  for (;;) {
    const IoStatus t = takeLine(line);
    if (t == IoStatus::Ok) return t;
    if (t == IoStatus::TooLong) {
      setError(error, "line longer than " + std::to_string(kRobotMaxLineBytes) + " bytes");
      return t;
    }
    const IoStatus f = fill(error);
    if (f == IoStatus::Ok) continue;
    if (f != IoStatus::WouldBlock) return f;
    const IoStatus w = waitFor(fd_, POLLIN, deadline, error);
    if (w == IoStatus::Timeout) {
      setError(error, "timed out");
      return w;
    }
    if (w != IoStatus::Ok) return w;
  }
}

ListenSocket::~ListenSocket() { close(); }

void ListenSocket::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void ListenSocket::listenOn(const std::string& host, int port) {
  close();
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* found = nullptr;
  const std::string service = std::to_string(port);
  const int rc =
      ::getaddrinfo(host.empty() ? nullptr : host.c_str(), service.c_str(), &hints, &found);
  const std::string where = host + ":" + std::to_string(port);
  if (rc != 0 || !found)
    throw std::runtime_error("robot server: cannot resolve " + where + " (" + gai_strerror(rc) +
                             ")");
  std::string last = "no address";
  for (addrinfo* a = found; a; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
    if (fd < 0) continue;
    const int one = 1;
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd, a->ai_addr, a->ai_addrlen) == 0 && ::listen(fd, SOMAXCONN) == 0) {
      fcntl(fd, F_SETFL, fcntl(fd, F_GETFL, 0) | O_NONBLOCK);
      sockaddr_storage addr{};
      socklen_t len = sizeof addr;
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
      port_ = addr.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&addr)->sin6_port)
                                         : ntohs(reinterpret_cast<sockaddr_in*>(&addr)->sin_port);
      fd_ = fd;
      ::freeaddrinfo(found);
      return;
    }
    last = errnoText();
    ::close(fd);
  }
  ::freeaddrinfo(found);
  throw std::runtime_error("robot server: cannot listen on " + where + " (" + last + ")");
}

LineSocket ListenSocket::acceptOne(int* error_number) {
  if (error_number) *error_number = 0;
  if (fd_ < 0) return {};
  int fd = -1;
  do {
    fd = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
  } while (fd < 0 && errno == EINTR);
  if (fd < 0) {
    if (error_number) *error_number = errno;
    return {};
  }
  return LineSocket(fd);
}

}  // namespace eq
