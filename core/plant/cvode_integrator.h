// RAII wrapper around SUNDIALS CVODE (BDF, dense direct linear solver). Owns the SUNContext,
// vectors, matrix and linear solver; move-only. No exception unwinds through CVODE's C frames.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <string>

namespace eq {

/// ydot = f(t, y). Return 0 on success, > 0 for a recoverable error (CVODE retries with a smaller
/// step), < 0 for an unrecoverable one.
using OdeRhs = std::function<int(double t, const double* y, double* ydot)>;
/// Dense Jacobian df/dy written column-major into `jac` (n x n). Same return convention.
using OdeJacobian = std::function<int(double t, const double* y, const double* fy, double* jac)>;

struct CvodeOptions {
  double relative_tolerance{1e-6};
  Eigen::VectorXd absolute_tolerance;  ///< per state
  double max_step_s{0.0};              ///< 0: no limit
  long max_steps{20000};               ///< per integrateTo call
};

struct CvodeStats {
  long steps{0};
  long rhs_evaluations{0};  ///< including those for finite-difference Jacobians
  long jacobian_evaluations{0};
  long error_test_failures{0};
  long nonlinear_convergence_failures{0};
};

class CvodeIntegrator {
 public:
  /// Throws std::runtime_error if SUNDIALS cannot allocate.
  CvodeIntegrator(int state_size, OdeRhs rhs, const CvodeOptions& options,
                  OdeJacobian jacobian = {});
  ~CvodeIntegrator();
  CvodeIntegrator(CvodeIntegrator&&) noexcept;
  CvodeIntegrator& operator=(CvodeIntegrator&&) noexcept;
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  /// Restarts the integration at (t, y): needed after any discontinuity of the right-hand side
  /// (a new stimulation, a new external force).
  void reinitialise(double t_s, const Eigen::VectorXd& y);
  /// Integrates to `t_out_s`; on success `y` holds the (interpolated) state there.
  /// Returns 0 on success, else the negative CVODE flag; `message` receives its name.
  int integrateTo(double t_out_s, Eigen::VectorXd& y, std::string* message);
  double time_s() const;
  CvodeStats stats() const;  ///< cumulative since construction

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace eq
