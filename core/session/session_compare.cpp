// SessionWorker::compareMethods: the paper's method comparison (Sec. IV-E, V-A, Fig. 6) from the
// workbench, one method after the other on fresh plants, on the worker thread.
#include <QElapsedTimer>
#include <chrono>

#include "core/learn/baselines.h"
#include "core/project/plant_factory.h"
#include "core/session/session_state.h"
#include "core/session/session_worker.h"

namespace eq {
void SessionWorker::compareMethods() {
  if (!session_ || shutdown_.load()) return;
  Project project = session_->project;
  if (project.babbling.model.training.threads == 0)  // the workbench trains on one thread
    project.babbling.model.training.threads = 1;
  const std::vector<MethodDescription>& methods = allMethods();
  const int budget = project.babbling.samples;
  const int total = budget * static_cast<int>(methods.size());
  EvaluationSnapshot ev;
  ev.kind = EvaluationSnapshot::Kind::Compare;
  ev.samples = budget;
  beginJob();
  QElapsedTimer clock, since_status;
  clock.start();
  since_status.start();
  for (size_t k = 0; k < methods.size() && !aborting(); ++k) {
    const MethodDescription& d = methods[k];
    MethodResult r;
    r.name = d.name;
    r.label = d.label;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      GuardedPlant plant(makePlant(project));
      plant.setAbort([this] { return aborting(); });
      MethodLearner learner(plant, project.babbling, d.method);
      if (!learner.initialise(&r.message)) throw std::runtime_error(r.message);
      learner.babbler().run(budget, [&](const StepReport& step) {
        if (since_status.elapsed() >= 100) {
          since_status.restart();
          const int done = static_cast<int>(k) * budget + step.n;
          const double eta = clock.elapsed() / 1000.0 / std::max(done, 1) * (total - done);
          setStatus(RunStatus::Activity::Evaluating,
                    QString("comparing methods: %1 (%2 of %3), sample %4 / %5")
                        .arg(QString::fromStdString(d.label)).arg(k + 1).arg(methods.size())
                        .arg(step.n).arg(budget),
                    done, total, eta);
        }
        return !aborting();
      });
      const Babbler& b = learner.babbler();
      const TargetList grid = projectEvaluationGrid(project.evaluation, b.x0(), b.trainingTargets());
      const PolicyFn pi = [&](const Eigen::Vector2d& x) { return learner.policy(x); };
      const GridEvaluation g = eq::evaluateGrid(plant, pi, grid, learner.config().settle,
                                                project.evaluation.grid_from_rest,
                                                Rng::deriveSeed(project.seed, 7));
      r.grid = summariseAllReaches(g);
      r.samples = static_cast<int>(b.dataset().samples.size());
      r.ok = !aborting();
    } catch (const std::exception& e) {
      r.message = e.what();
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ev.methods.push_back(r);
  }
  ev.ok = !aborting();
  endJob();
  if (ev.ok) emit evaluationDone(ev);
  else if (!shutdown_.load()) emit failed("method comparison cancelled");
  idle();
}

}  // namespace eq
