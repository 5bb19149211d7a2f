// Target sets of Driess et al. 2018 Sec. IV-C / V: the training path of goal-directed babbling
// (each target one step from the last, centred on x0 = phi(u0), repeated in passes), the
// evaluation grid of targets off that path, and the circle of the tracking test.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/base/field_table.h"

namespace eq {

/// Targets in the plane of the hand (metres).
using TargetList = std::vector<Eigen::Vector2d>;

/// The training path. One pass holds targets_per_pass targets; every target, including the
/// first of a pass (one step from the last, which is x0), lies exactly step_m from its
/// predecessor, so passes join into one closed path (target n = path[n % targets_per_pass]).
///
/// "star" (paper Fig. 5a, 8a): `rays` rays evenly spaced in angle from start_angle_rad (measured
///   from +x towards +y); ray r goes out k_r steps from x0 and back k_r steps to x0. Uniform
///   k = targets_per_pass / (2 rays) unless ray_steps gives k_r per ray (then sum 2 k_r must
///   equal targets_per_pass). The uniform star's mean is exactly x0. Ray length k_r step_m.
/// "spiral": an Archimedean spiral r = b theta, b = spiral_pitch_m / (2 pi), out
///   targets_per_pass / 2 steps of chord step_m from x0, then back along the same points to x0.
///
/// Workspace limits (checked, never silently shrunk): every target within max_radius_m of x0
/// (if > 0) and inside [workspace_min_m, workspace_max_m] (if both have size 2).
struct TargetPathConfig {
  std::string shape{"star"};    ///< "star" or "spiral"
  int targets_per_pass{300};    ///< paper: 300 (robot reference star: 8 rays x 2 steps = 32)
  double step_m{0.01};          ///< distance between consecutive targets (paper: 1 cm)
  int rays{15};                 ///< star: ray count; 15 x 10 steps = 10 cm rays for 300 targets
  std::vector<int> ray_steps;   ///< star: optional steps per ray (size rays), e.g. a band
  double start_angle_rad{0.0};  ///< star: first ray's angle; spiral: angle of the first step
  double spiral_pitch_m{0.03};  ///< spiral: radial distance between turns, > step_m
  double max_radius_m{0.0};     ///< > 0: all targets within this distance of x0
  Eigen::VectorXd workspace_min_m, workspace_max_m;  ///< size 0 (unchecked) or 2 each
};

/// The settings table of TargetPathConfig (project section "babbling.targets"; the shape is a
/// choice of targetPathShapes(), read by the project loader).
const std::vector<Field<TargetPathConfig>>& targetPathFields();

/// Names accepted by TargetPathConfig::shape.
std::vector<std::string> targetPathShapes();

/// One pass of the training path around x0 (targets_per_pass targets, see TargetPathConfig).
/// Throws std::invalid_argument naming the field for an unknown shape (listing the known ones),
/// non-positive sizes, a targets_per_pass that the shape cannot split (odd, or not divisible by
/// 2 rays), or a path that leaves max_radius_m or the workspace box.
TargetList trainingPath(const Eigen::Vector2d& x0_m, const TargetPathConfig& cfg);

/// Target n >= 0 of the repeated path: path[n % path.size()]. Throws std::invalid_argument if
/// the path is empty or n < 0.
Eigen::Vector2d trainingTarget(const TargetList& path, long long n);

/// nx x ny grid on [center - half_width, center + half_width] in each axis (corners included),
/// shifted by offset_m; row by row (y outer, x inner). For an even count per axis no grid point
/// lies on the centre lines through x0 (the arm: 6 x 6 = 36; the robot: 4 x 8 = 32). Check the
/// clearance to the training path with minDistanceToPath. A count of 1 puts that axis's single
/// row or column at the centre. Throws std::invalid_argument if nx, ny < 1 or a half width is
/// negative or not finite.
TargetList evaluationGrid(const Eigen::Vector2d& center_m, double half_width_x_m,
                          double half_width_y_m, int nx, int ny,
                          const Eigen::Vector2d& offset_m = Eigen::Vector2d::Zero());

/// Smallest distance (m) from any point of `points` to any target of `path`; +infinity if
/// either is empty.
double minDistanceToPath(const TargetList& points, const TargetList& path);

/// A small shift for a grid so that it keeps clear of the training path: among shifts on a
/// lattice of resolution_m within +-max_shift_m per axis, the shortest one (ties: lattice order)
/// whose clearance minDistanceToPath(grid + shift, path) reaches min_clearance_m; if none does,
/// the one with the largest clearance. Zero if the grid is already clear. Pass the result as
/// evaluationGrid's offset_m. Defaults: 2 mm clearance, up to half a 1 cm step, 0.5 mm lattice.
/// Throws std::invalid_argument unless resolution_m > 0 and max_shift_m >= 0.
Eigen::Vector2d clearanceOffset(const TargetList& grid, const TargetList& path,
                                double min_clearance_m = 0.002, double max_shift_m = 0.005,
                                double resolution_m = 0.0005);

/// `count` targets evenly spaced on the circle (center, radius), counter-clockwise from
/// start_angle_rad (paper Fig. 4b: 50 targets followed in 5 s). Throws std::invalid_argument if
/// count < 1 or radius_m < 0.
TargetList circleTargets(const Eigen::Vector2d& center_m, double radius_m, int count = 50,
                         double start_angle_rad = 0.0);

}  // namespace eq
