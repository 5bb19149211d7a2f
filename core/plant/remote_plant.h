// The robot bridge: a Plant whose body is on the other end of a TCP connection, speaking the
// line-delimited JSON protocol of docs/robot-protocol.md. Enforces safety on our side: clamped
// stimulations, a maximum rate of change, deadlines on every reply, zero stimulation on any
// failure and on destruction, and an emergency stop.
#pragma once

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <string>

#include "core/plant/plant.h"
#include "core/plant/robot_connection.h"
#include "core/plant/robot_protocol.h"
#include "core/plant/robot_socket.h"

namespace eq {

/// A robot (or a simulated plant served by `equilibria robot-server`) behind the Plant seam.
/// Failures are values: a lost connection, a timeout, a malformed or out-of-range reply and an
/// emergency stop latch a fault (fault(): Disconnected or Stopped, with a message naming the
/// robot and the problem); every later advance() returns it at once and observe() returns the
/// last good reading. Not thread-safe, except emergencyStop().
class RemotePlant final : public Plant {
 public:
  /// Connects, says hello and checks the announced controls against
  /// connection.expected_controls (if not empty). Throws std::runtime_error naming host:port and
  /// the problem (refused, timed out, no hello reply, wrong version, other controls) and
  /// std::invalid_argument for bad settings (timeouts <= 0, max_rate_per_s < 0).
  explicit RemotePlant(const RobotConnection& connection);
  /// Sends zero stimulation (best effort, short deadline) and closes the connection.
  ~RemotePlant() override;
  RemotePlant(const RemotePlant&) = delete;
  RemotePlant& operator=(const RemotePlant&) = delete;

  /// From the hello: kind "remote", control names and limits, observation names, antagonist
  /// pairs; no exact state; deterministic as the server says.
  PlantInfo info() const override;
  /// Sends reset (the robot goes to rest; seed reseeds simulated noise). On failure the fault
  /// is latched and the next advance() reports it.
  void reset(std::uint64_t seed) override;
  /// Clamps `control` to the limits, ramps it at most max_rate_per_s from the last set point and
  /// holds it for dt_s on the robot (one `set` per ramp chunk of at most 10 ms, one `set` once
  /// the ramp is done). Throws std::invalid_argument on a wrong size, NaN or negative dt_s.
  StepResult advance(const Eigen::VectorXd& control, double dt_s) override;
  /// One `read`: the measured hand position [m]. After a fault: the last good reading.
  Eigen::VectorXd observe() const override;
  /// Hand speed from the last `set` reply [m/s].
  double handSpeed_m_per_s() const override;
  /// `ready` from the last `set` reply.
  bool settleReady() const override;
  /// Time of the last reply [s].
  double time_s() const override;
  /// Last reading, joint angles (if the robot sends them) and the set points per control.
  PlantSnapshot snapshot() const override;
  StepResult fault() const override;

  /// Emergency stop: zero stimulation now. Sends `stop` on a separate connection (so it works
  /// from another thread while the learner waits on this one) and latches a Stopped fault
  /// that the learner's next advance() reports. Returns the server's acknowledgement or the
  /// reason it could not be delivered. Thread-safe.
  std::string emergencyStop();

  /// The plant kind the server announced ("pneumatic_arm", ...).
  const std::string& servedKind() const { return served_kind_; }
  const RobotConnection& connection() const { return connection_; }
  /// The set point now held on the robot (after clamping and ramping).
  const Eigen::VectorXd& setPoint() const { return u_cmd_; }

 private:
  // one request/reply; false = the session ended (fault latched) or the server refused
  bool request(const RobotRequest& message, RobotReply* reply, double timeout_s,
               StepResult* refusal) const;
  void latch(StepStatus status, const std::string& message) const;
  // false (fault latched) unless min <= value <= max
  bool inRange(const char* cmd, const char* key, double value, double min, double max) const;
  void handleHello(const RobotHelloReply& reply);
  std::string where() const;

  RobotConnection connection_;
  mutable LineSocket socket_;
  mutable long long next_id_{1};
  mutable StepResult fault_;
  std::atomic<bool> estop_requested_{false};
  PlantInfo info_;
  std::string served_kind_;
  Eigen::VectorXd obs_min_, obs_max_;
  Eigen::VectorXd u_cmd_;
  mutable Eigen::VectorXd last_x_;
  Eigen::VectorXd q_;
  double time_s_{0.0};
  double speed_m_per_s_{0.0};
  bool ready_{true};
};

/// Opens a new connection to the robot, says hello and sends `stop` (zero stimulation, latched).
/// Returns the acknowledgement text; throws std::runtime_error naming host:port if the robot
/// cannot be reached or does not acknowledge within the connection's timeouts.
std::string sendEmergencyStop(const RobotConnection& connection);

}  // namespace eq
