// The numbers Driess et al. (ICRA 2018) report, in one place: `run`, `compare`, `figures` and the
// workbench print them beside ours. Sec. V-A is the simulated arm, Sec. V-B the pneumatic robot.
#pragma once

namespace eq::paper {

// Sec. V-A, grid of 36 targets after 1200 samples (ours, lambda = 1)
constexpr double kGridMeanErrorMm = 1.6;
constexpr double kGridSdErrorMm = 1.1;
constexpr int kGridTargets = 36;
constexpr int kGridZeroComponentSolutions = 0;  ///< of 36, lambda = 1
// Sec. V-B, the real robot's grid
constexpr double kRobotGridMeanErrorMm = 8.0;
constexpr double kRobotGridSdErrorMm = 4.0;
// Fig. 4b: circle in 5 s, mean distance of the hand from the circle
constexpr double kCircleErrorMm = 8.0;
// Fig. 7: final hand drift of the nullspace run, x and y
constexpr double kDriftWithFeedbackMm[2] = {1.0, 2.0};
constexpr double kDriftWithoutFeedbackMm[2] = {8.0, 20.0};
// Fig. 6 / Sec. V-A, the method comparison
constexpr double kUniformMeanErrorMm = 87.8;
constexpr double kUniformSdErrorMm = 48.3;
constexpr double kLambda0MeanErrorMm = 12.0;
constexpr int kLambda0ZeroComponentSolutions = 30;  ///< of 36
constexpr int kBudgetSamples = 1200;
constexpr int kLambda0DatasetZeroSamples = 910;  ///< of 1200 with a zero component
constexpr int kOursDatasetZeroSamples = 133;

}  // namespace eq::paper
