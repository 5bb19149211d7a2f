#include "core/learn/target_paths.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace eq {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kLimitSlack_m = 1e-12;  // rounding allowance of the workspace checks

std::string knownShapesText() {
  std::string text;
  for (const std::string& s : targetPathShapes()) text += (text.empty() ? "" : ", ") + s;
  return text;
}

Eigen::Vector2d direction(double angle_rad) {
  return Eigen::Vector2d(std::cos(angle_rad), std::sin(angle_rad));
}

// star (Fig. 5a): out k_r steps along ray r, back k_r steps to x0, ray after ray
TargetList starPath(const Eigen::Vector2d& x0, const TargetPathConfig& cfg) {
  if (cfg.rays < 1) throw std::invalid_argument("TargetPathConfig.rays: must be >= 1");
  std::vector<int> steps = cfg.ray_steps;
  if (steps.empty()) {
    if (cfg.targets_per_pass % (2 * cfg.rays) != 0)
      throw std::invalid_argument(
          "TargetPathConfig.targets_per_pass: " + std::to_string(cfg.targets_per_pass) +
          " is not a multiple of 2 * rays = " + std::to_string(2 * cfg.rays));
    steps.assign(static_cast<std::size_t>(cfg.rays), cfg.targets_per_pass / (2 * cfg.rays));
  } else {
    if (static_cast<int>(steps.size()) != cfg.rays)
      throw std::invalid_argument("TargetPathConfig.ray_steps: size must equal rays");
    for (int k : steps)
      if (k < 1) throw std::invalid_argument("TargetPathConfig.ray_steps: entries must be >= 1");
    const int total = 2 * std::accumulate(steps.begin(), steps.end(), 0);
    if (total != cfg.targets_per_pass)
      throw std::invalid_argument("TargetPathConfig.ray_steps: 2 * sum = " + std::to_string(total) +
                                  " differs from targets_per_pass");
  }
  TargetList path;
  path.reserve(static_cast<std::size_t>(cfg.targets_per_pass));
  for (int r = 0; r < cfg.rays; ++r) {
    const Eigen::Vector2d dir = direction(cfg.start_angle_rad + 2.0 * kPi * r / cfg.rays);
    const int k = steps[static_cast<std::size_t>(r)];
    for (int j = 1; j <= k; ++j) path.push_back(x0 + (j * cfg.step_m) * dir);      // out
    for (int j = k - 1; j >= 0; --j) path.push_back(x0 + (j * cfg.step_m) * dir);  // back
  }
  return path;
}

// point of the Archimedean spiral r = b theta around x0
Eigen::Vector2d spiralPoint(const Eigen::Vector2d& x0, double b, double angle0, double theta) {
  return x0 + (b * theta) * direction(angle0 + theta);
}

// spiral: chords of exactly step_m outwards (bisection on theta), then back over the same points
TargetList spiralPath(const Eigen::Vector2d& x0, const TargetPathConfig& cfg) {
  if (cfg.targets_per_pass % 2 != 0)
    throw std::invalid_argument("TargetPathConfig.targets_per_pass: must be even for a spiral");
  if (!(cfg.spiral_pitch_m > cfg.step_m))
    throw std::invalid_argument("TargetPathConfig.spiral_pitch_m: must exceed step_m");
  const double b = cfg.spiral_pitch_m / (2.0 * kPi);
  const double a0 = cfg.start_angle_rad;
  const int half = cfg.targets_per_pass / 2;
  std::vector<double> thetas{0.0};
  TargetList out{x0};
  for (int j = 1; j <= half; ++j) {
    const double t_prev = thetas.back();
    const Eigen::Vector2d p_prev = out.back();
    auto chord = [&](double t) { return (spiralPoint(x0, b, a0, t) - p_prev).norm(); };
    // bracket the first crossing chord = step_m by doubling an arc-length guess
    double lo = t_prev;
    double delta = cfg.step_m / (b * std::sqrt(1.0 + t_prev * t_prev));
    double hi = t_prev + delta;
    while (chord(hi) < cfg.step_m) {
      lo = hi;
      delta *= 2.0;
      hi = t_prev + delta;
    }
    // bisection to the last bit
    for (int it = 0; it < 200 && hi - lo > 0.0; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (mid <= lo || mid >= hi) break;
      (chord(mid) < cfg.step_m ? lo : hi) = mid;
    }
    const double t = std::abs(chord(lo) - cfg.step_m) < std::abs(chord(hi) - cfg.step_m) ? lo : hi;
    thetas.push_back(t);
    out.push_back(spiralPoint(x0, b, a0, t));
  }
  // out: p_1 .. p_half; back: p_(half-1) .. p_0 = x0
  TargetList path(out.begin() + 1, out.end());
  for (int j = half - 1; j >= 0; --j) path.push_back(out[static_cast<std::size_t>(j)]);
  return path;
}

// the workspace limits of TargetPathConfig
void checkLimits(const TargetList& path, const Eigen::Vector2d& x0, const TargetPathConfig& cfg) {
  const bool box = cfg.workspace_min_m.size() == 2 && cfg.workspace_max_m.size() == 2;
  for (std::size_t n = 0; n < path.size(); ++n) {
    const Eigen::Vector2d& t = path[n];
    if (cfg.max_radius_m > 0.0 && (t - x0).norm() > cfg.max_radius_m + kLimitSlack_m)
      throw std::invalid_argument("TargetPathConfig.max_radius_m: target " + std::to_string(n) +
                                  " lies " + std::to_string((t - x0).norm()) +
                                  " m from x0, more than " + std::to_string(cfg.max_radius_m));
    if (box && ((t.array() < cfg.workspace_min_m.array() - kLimitSlack_m).any() ||
                (t.array() > cfg.workspace_max_m.array() + kLimitSlack_m).any()))
      throw std::invalid_argument("TargetPathConfig.workspace_min_m/workspace_max_m: target " +
                                  std::to_string(n) + " (" + std::to_string(t.x()) + ", " +
                                  std::to_string(t.y()) + ") m leaves the workspace box");
  }
}

}  // namespace

std::vector<std::string> targetPathShapes() { return {"star", "spiral"}; }

const std::vector<Field<TargetPathConfig>>& targetPathFields() {
  using T = TargetPathConfig;
  static const std::vector<Field<T>> table{
      field("targets_per_pass", &T::targets_per_pass, 2, 1000000, "",
            "Targets in one pass of the training path (paper: 300)."),
      field("step_m", &T::step_m, 1e-5, 1.0, "m",
            "Distance between consecutive targets (paper: 1 cm)."),
      field("rays", &T::rays, 1, 10000, "", "Star: number of rays."),
      field("ray_steps", &T::ray_steps, 1, 100000, "",
            "Star: optional steps per ray (one entry per ray), e.g. a band."),
      field("start_angle_deg", &T::start_angle_rad, -360, 360, "deg",
            "Star: angle of the first ray; spiral: angle of the first step.")
          .inDegrees(),
      field("spiral_pitch_m", &T::spiral_pitch_m, 1e-5, 10.0, "m",
            "Spiral: radial distance between turns (> step_m)."),
      field("max_radius_m", &T::max_radius_m, 0.0, 10.0, "m",
            "> 0: every target within this distance of x0 (checked, never shrunk)."),
      field("workspace_min_m", &T::workspace_min_m, -10, 10, "m",
            "Optional lower corner (x, y) of the workspace every target must lie in.")
          .sized(2)
          .omitEmpty(),
      field("workspace_max_m", &T::workspace_max_m, -10, 10, "m",
            "Optional upper corner (x, y) of the workspace every target must lie in.")
          .sized(2)
          .omitEmpty(),
  };
  return table;
}

TargetList trainingPath(const Eigen::Vector2d& x0_m, const TargetPathConfig& cfg) {
  // common checks
  if (!x0_m.allFinite()) throw std::invalid_argument("trainingPath: x0 is not finite");
  if (cfg.targets_per_pass < 1)
    throw std::invalid_argument("TargetPathConfig.targets_per_pass: must be >= 1");
  if (!(cfg.step_m > 0.0) || !std::isfinite(cfg.step_m))
    throw std::invalid_argument("TargetPathConfig.step_m: must be finite and > 0");
  if (!std::isfinite(cfg.start_angle_rad) || !std::isfinite(cfg.max_radius_m))
    throw std::invalid_argument("TargetPathConfig.start_angle_rad/max_radius_m: not finite");
  const auto box_size_ok = [](const Eigen::VectorXd& v) { return v.size() == 0 || v.size() == 2; };
  if (!box_size_ok(cfg.workspace_min_m) || !box_size_ok(cfg.workspace_max_m) ||
      cfg.workspace_min_m.size() != cfg.workspace_max_m.size())
    throw std::invalid_argument("TargetPathConfig.workspace_min_m/workspace_max_m: sizes 0 or 2");
  // the shape
  TargetList path;
  if (cfg.shape == "star") {
    path = starPath(x0_m, cfg);
  } else if (cfg.shape == "spiral") {
    path = spiralPath(x0_m, cfg);
  } else {
    throw std::invalid_argument("TargetPathConfig.shape: unknown shape \"" + cfg.shape +
                                "\" (known: " + knownShapesText() + ")");
  }
  checkLimits(path, x0_m, cfg);
  return path;
}

Eigen::Vector2d trainingTarget(const TargetList& path, long long n) {
  if (path.empty()) throw std::invalid_argument("trainingTarget: empty path");
  if (n < 0) throw std::invalid_argument("trainingTarget: n must be >= 0");
  return path[static_cast<std::size_t>(n % static_cast<long long>(path.size()))];
}

TargetList evaluationGrid(const Eigen::Vector2d& center_m, double half_width_x_m,
                          double half_width_y_m, int nx, int ny, const Eigen::Vector2d& offset_m) {
  if (nx < 1 || ny < 1) throw std::invalid_argument("evaluationGrid: nx and ny must be >= 1");
  if (!(half_width_x_m >= 0.0) || !(half_width_y_m >= 0.0) || !std::isfinite(half_width_x_m) ||
      !std::isfinite(half_width_y_m))
    throw std::invalid_argument("evaluationGrid: half widths must be finite and >= 0");
  // evenly spaced coordinates from -hw to +hw, corners included
  auto coordinate = [](int i, int n, double hw) {
    return n == 1 ? 0.0 : -hw + 2.0 * hw * static_cast<double>(i) / static_cast<double>(n - 1);
  };
  TargetList grid;
  grid.reserve(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix)
      grid.push_back(
          center_m + offset_m +
          Eigen::Vector2d(coordinate(ix, nx, half_width_x_m), coordinate(iy, ny, half_width_y_m)));
  return grid;
}

double minDistanceToPath(const TargetList& points, const TargetList& path) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& p : points)
    for (const Eigen::Vector2d& t : path) best = std::min(best, (p - t).norm());
  return best;
}

Eigen::Vector2d clearanceOffset(const TargetList& grid, const TargetList& path,
                                double min_clearance_m, double max_shift_m, double resolution_m) {
  if (!(resolution_m > 0.0) || !(max_shift_m >= 0.0) || !std::isfinite(max_shift_m))
    throw std::invalid_argument("clearanceOffset: need resolution_m > 0 and max_shift_m >= 0");
  // scan the lattice of shifts; keep the shortest clear one, else the clearest one
  const int k = static_cast<int>(std::floor(max_shift_m / resolution_m + 1e-9));
  Eigen::Vector2d best_clear = Eigen::Vector2d::Zero(), best_any = Eigen::Vector2d::Zero();
  bool found_clear = false;
  double best_clearance = -1.0;
  for (int iy = -k; iy <= k; ++iy) {
    for (int ix = -k; ix <= k; ++ix) {
      const Eigen::Vector2d shift(ix * resolution_m, iy * resolution_m);
      if (found_clear && shift.norm() >= best_clear.norm()) continue;
      TargetList shifted = grid;
      for (Eigen::Vector2d& p : shifted) p += shift;
      const double clearance = minDistanceToPath(shifted, path);
      if (clearance >= min_clearance_m) {
        best_clear = shift;
        found_clear = true;
      } else if (!found_clear && clearance > best_clearance) {
        best_clearance = clearance;
        best_any = shift;
      }
    }
  }
  return found_clear ? best_clear : best_any;
}

TargetList circleTargets(const Eigen::Vector2d& center_m, double radius_m, int count,
                         double start_angle_rad) {
  if (count < 1) throw std::invalid_argument("circleTargets: count must be >= 1");
  if (!(radius_m >= 0.0) || !std::isfinite(radius_m))
    throw std::invalid_argument("circleTargets: radius_m must be finite and >= 0");
  TargetList targets;
  targets.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i)
    targets.push_back(center_m + radius_m * direction(start_angle_rad + 2.0 * kPi * i / count));
  return targets;
}

}  // namespace eq
