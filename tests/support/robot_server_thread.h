// A RobotServer on its own thread, on a free loopback port, for the robot tests.
#pragma once

#include <atomic>
#include <memory>
#include <thread>

#include "core/plant/plant.h"
#include "core/plant/robot_server.h"

namespace eq_test {

/// Serves `plant` (owned) with `options` (the port is replaced by a free one) until destroyed
/// or shutdown().
class RobotServerThread {
 public:
  RobotServerThread(std::unique_ptr<eq::Plant> plant, eq::RobotServerOptions options)
      : plant_(std::move(plant)) {
    options.port = 0;
    server_ = std::make_unique<eq::RobotServer>(*plant_, options);
    port_ = server_->listen();
    thread_ = std::thread([this] { alive_ = server_->serve(stop_); });
  }
  ~RobotServerThread() { shutdown(); }
  RobotServerThread(const RobotServerThread&) = delete;
  RobotServerThread& operator=(const RobotServerThread&) = delete;
  void shutdown() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  int port() const { return port_; }
  eq::Plant& plant() { return *plant_; }

 private:
  std::unique_ptr<eq::Plant> plant_;
  std::unique_ptr<eq::RobotServer> server_;
  std::atomic<bool> stop_{false};
  bool alive_{true};
  int port_{0};
  std::thread thread_;
};

}  // namespace eq_test
