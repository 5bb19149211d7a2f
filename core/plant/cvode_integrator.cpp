#include "core/plant/cvode_integrator.h"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace eq {

struct CvodeIntegrator::Impl {
  int n{0};
  OdeRhs rhs;
  OdeJacobian jacobian;
  SUNContext ctx{nullptr};
  N_Vector y{nullptr};
  N_Vector abstol{nullptr};
  SUNMatrix A{nullptr};
  SUNLinearSolver LS{nullptr};
  void* mem{nullptr};
  double t{0.0};
  CvodeStats previous;  // stats accumulated before the last CVodeReInit (which resets counters)

  ~Impl() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (abstol) N_VDestroy(abstol);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }

  // trampolines: catch everything, CVODE must never see an exception
  static int rhsTrampoline(sunrealtype t, N_Vector y, N_Vector ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    try {
      return self->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
    } catch (...) {
      return -1;
    }
  }
  static int jacTrampoline(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void* user,
                           N_Vector, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(user);
    try {
      return self->jacobian(t, N_VGetArrayPointer(y), N_VGetArrayPointer(fy),
                            SUNDenseMatrix_Data(J));
    } catch (...) {
      return -1;
    }
  }

  CvodeStats current() const {
    CvodeStats s = previous;
    long v = 0;
    if (CVodeGetNumSteps(mem, &v) == CV_SUCCESS) s.steps += v;
    if (CVodeGetNumRhsEvals(mem, &v) == CV_SUCCESS) s.rhs_evaluations += v;
    if (CVodeGetNumLinRhsEvals(mem, &v) == CV_SUCCESS) s.rhs_evaluations += v;
    if (CVodeGetNumJacEvals(mem, &v) == CV_SUCCESS) s.jacobian_evaluations += v;
    if (CVodeGetNumErrTestFails(mem, &v) == CV_SUCCESS) s.error_test_failures += v;
    if (CVodeGetNumNonlinSolvConvFails(mem, &v) == CV_SUCCESS)
      s.nonlinear_convergence_failures += v;
    return s;
  }
};

namespace {
void check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(std::string("CVODE setup failed in ") + what);
}
// CVODE prints every error to stderr by default; failures are reported as status values instead.
void silentErrorHandler(int, const char*, const char*, char*, void*) {}
}  // namespace

CvodeIntegrator::CvodeIntegrator(int n, OdeRhs rhs, const CvodeOptions& o, OdeJacobian jac)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.n = n;
  d.rhs = std::move(rhs);
  d.jacobian = std::move(jac);
  if (SUNContext_Create(nullptr, &d.ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  d.y = N_VNew_Serial(n, d.ctx);
  d.abstol = N_VNew_Serial(n, d.ctx);
  if (!d.y || !d.abstol) throw std::runtime_error("N_VNew_Serial failed");
  N_VConst(0.0, d.y);
  if (o.absolute_tolerance.size() != n)
    throw std::invalid_argument("CvodeOptions.absolute_tolerance: size must equal the state size");
  std::memcpy(N_VGetArrayPointer(d.abstol), o.absolute_tolerance.data(), sizeof(double) * n);
  d.mem = CVodeCreate(CV_BDF, d.ctx);
  if (!d.mem) throw std::runtime_error("CVodeCreate failed");
  check(CVodeInit(d.mem, &Impl::rhsTrampoline, 0.0, d.y), "CVodeInit");
  check(CVodeSetUserData(d.mem, &d), "CVodeSetUserData");
  check(CVodeSetErrHandlerFn(d.mem, &silentErrorHandler, nullptr), "CVodeSetErrHandlerFn");
  check(CVodeSVtolerances(d.mem, o.relative_tolerance, d.abstol), "CVodeSVtolerances");
  d.A = SUNDenseMatrix(n, n, d.ctx);
  d.LS = SUNLinSol_Dense(d.y, d.A, d.ctx);
  if (!d.A || !d.LS) throw std::runtime_error("dense matrix / linear solver allocation failed");
  check(CVodeSetLinearSolver(d.mem, d.LS, d.A), "CVodeSetLinearSolver");
  if (d.jacobian) check(CVodeSetJacFn(d.mem, &Impl::jacTrampoline), "CVodeSetJacFn");
  if (o.max_step_s > 0.0) check(CVodeSetMaxStep(d.mem, o.max_step_s), "CVodeSetMaxStep");
  check(CVodeSetMaxNumSteps(d.mem, o.max_steps), "CVodeSetMaxNumSteps");
}

CvodeIntegrator::~CvodeIntegrator() = default;
CvodeIntegrator::CvodeIntegrator(CvodeIntegrator&&) noexcept = default;
CvodeIntegrator& CvodeIntegrator::operator=(CvodeIntegrator&&) noexcept = default;

void CvodeIntegrator::reinitialise(double t_s, const Eigen::VectorXd& y) {
  Impl& d = *impl_;
  d.previous = d.current();
  std::memcpy(N_VGetArrayPointer(d.y), y.data(), sizeof(double) * d.n);
  check(CVodeReInit(d.mem, t_s, d.y), "CVodeReInit");
  d.t = t_s;
}

int CvodeIntegrator::integrateTo(double t_out_s, Eigen::VectorXd& y, std::string* message) {
  Impl& d = *impl_;
  if (t_out_s <= d.t) {
    y = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(d.y), d.n);
    return 0;
  }
  sunrealtype t_reached = d.t;
  const int flag = CVode(d.mem, t_out_s, d.y, &t_reached, CV_NORMAL);
  d.t = t_reached;
  y = Eigen::Map<const Eigen::VectorXd>(N_VGetArrayPointer(d.y), d.n);
  if (flag < 0) {
    if (message) {
      char* name = CVodeGetReturnFlagName(flag);  // malloc'ed by SUNDIALS
      *message = name ? name : "CVODE error";
      std::free(name);
    }
    return flag;
  }
  return 0;
}

double CvodeIntegrator::time_s() const { return impl_->t; }
CvodeStats CvodeIntegrator::stats() const { return impl_->current(); }

}  // namespace eq
