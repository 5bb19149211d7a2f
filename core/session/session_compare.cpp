// SessionWorker::compareMethods: the paper's method comparison (Sec. IV-E, V-A, Fig. 6) from the
// workbench, one method after the other on fresh plants, on the worker thread.
#include <QElapsedTimer>
#include <chrono>

#include "core/learn/baselines.h"
#include "core/project/plant_factory.h"
#include "core/run/experiment_engine.h"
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
  QElapsedTimer since_status;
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
      ExperimentEngine engine(plant, project, d.method);
      engine.setAbortCheck([this] { return aborting(); });
      if (!engine.initialise(&r.message)) throw std::runtime_error(r.message);
      engine.runToEnd([&](const EngineStep& es) {
        const StepReport& step = es.report;
        if (since_status.elapsed() >= 100) {
          since_status.restart();
          const int done = static_cast<int>(k) * budget + step.n;
          // this method's ETA, and each method after it as long as this one in all
          const double this_method_s = es.progress.elapsed_s + std::max(0.0, es.progress.eta_s);
          const double eta = std::max(0.0, es.progress.eta_s) +
                             static_cast<double>(methods.size() - k - 1) * this_method_s;
          setStatus(RunStatus::Activity::Evaluating,
                    QString("comparing methods: %1 (%2 of %3), sample %4 / %5")
                        .arg(QString::fromStdString(d.label))
                        .arg(k + 1)
                        .arg(methods.size())
                        .arg(step.n)
                        .arg(budget),
                    done, total, eta);
        }
        return !aborting();
      });
      r.grid = engine.evaluateGridNow().summary;
      r.samples = static_cast<int>(engine.babbler().dataset().samples.size());
      r.ok = !aborting();
    } catch (const std::exception& e) {
      r.message = e.what();
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ev.methods.push_back(r);
  }
  ev.ok = !aborting();
  endJob();
  if (ev.ok)
    emit evaluationDone(ev);
  else if (!shutdown_.load())
    emit failed("method comparison cancelled");
  idle();
}

}  // namespace eq
