// Where a robot is and how carefully we talk to it: the settings of a RemotePlant
// (docs/robot-protocol.md). Plain data and its settings table, so core/project can hold it.
#pragma once

#include <string>
#include <vector>

#include "core/base/field_table.h"

namespace eq {

/// Connection and client-side safety settings of a robot bridge (project: plant.connection).
struct RobotConnection {
  std::string host{"127.0.0.1"};  ///< host name or address of the robot server
  int port{7130};                 ///< TCP port of the robot server
  double connect_timeout_s{5.0};  ///< give up connecting (and on the hello reply) after this [s]
  /// Give up waiting for a reply after this long beyond the requested hold time [s]; a server
  /// that does not answer in time is treated as lost (the run ends, data kept).
  double reply_timeout_s{2.0};
  /// Give up waiting for the reply to a reset (back to rest; a real robot vents and waits for
  /// the arm to come to rest) after this long [s].
  double reset_timeout_s{10.0};
  /// Asked of the server in the hello: it zeroes the stimulation when no message arrives for
  /// this long (the learner stalled or the connection dropped) [s].
  double watchdog_s{1.0};
  /// Client-side limit on how fast any stimulation may change [1/s] (u in [0, 1]); set points
  /// are ramped inside advance(). 0 = no limit (bit-identical to an in-process plant).
  double max_rate_per_s{10.0};
  /// Controls the robot must announce in its hello, in order; empty = accept any.
  std::vector<std::string> expected_controls;

  bool operator==(const RobotConnection& o) const {
    return host == o.host && port == o.port && connect_timeout_s == o.connect_timeout_s &&
           reply_timeout_s == o.reply_timeout_s && reset_timeout_s == o.reset_timeout_s &&
           watchdog_s == o.watchdog_s && max_rate_per_s == o.max_rate_per_s &&
           expected_controls == o.expected_controls;
  }
  bool operator!=(const RobotConnection& o) const { return !(*this == o); }
};

/// The settings table of RobotConnection (project "plant.connection"; the host is a string,
/// expected_controls come from plant.controls). RemotePlant checks these ranges.
const std::vector<Field<RobotConnection>>& robotConnectionFields();

/// Parses "host:port" (e.g. "127.0.0.1:7130", "robot.local:7000") into a copy of `base` with
/// host and port replaced. Throws std::invalid_argument naming the text if the form is wrong or
/// the port is outside [1, 65535].
RobotConnection parseRobotAddress(const std::string& text, RobotConnection base = {});

}  // namespace eq
