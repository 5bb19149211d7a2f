// Project sections "state" (x0, the dataset, the network weights) and "history": learned data,
// not settings, so they have no settings tables.
#include "core/project/project_sections.h"

namespace eq {
namespace {

constexpr double kBig = 1e12;

QJsonArray matrixToJson(const Eigen::MatrixXf& W) {
  QJsonArray rows;
  for (int i = 0; i < W.rows(); ++i) {
    QJsonArray row;
    for (int j = 0; j < W.cols(); ++j) row.append(static_cast<double>(W(i, j)));
    rows.append(row);
  }
  return rows;
}

}  // namespace

void stateFromJson(JsonReader state, int m, Project& p) {
  p.x0_m = state.vector("x0_m", Eigen::Vector2d::Zero(), 2, -100, 100);
  const QJsonArray data = state.array("dataset");
  for (int i = 0; i < data.size(); ++i) {
    JsonReader s = state.element(data, i, "dataset");
    Sample smp;
    smp.u = s.vector("u", Eigen::VectorXd(), m, 0.0, 1.0);
    smp.u_policy = s.vector("u_policy", smp.u, m, 0.0, 1.0);
    smp.x = s.vector("x", Eigen::VectorXd(), 2, -100, 100);
    smp.x_ref = s.vector("x_ref", smp.x, 2, -100, 100);
    if (smp.u.size() != m || smp.x.size() != 2) s.fail("u", "u and x are required");
    smp.usable = s.boolean("usable", true);
    smp.noisy = s.boolean("noisy", false);
    smp.settle_time_s = s.number("settle_time_s", 0.0, 0.0, 1e6);
    smp.failure = s.string("failure", "");
    s.finish();
    p.dataset.samples.push_back(smp);
  }
  if (state.has("network")) {
    JsonReader net = state.object("network");
    const QJsonArray layers = net.array("layers");
    MlpWeights w;
    for (int l = 0; l < layers.size(); ++l) {
      JsonReader layer = net.element(layers, l, "layers");
      const QJsonArray rows = layer.array("W");
      const Eigen::VectorXd b = layer.vector("b", Eigen::VectorXd(), -1, -1e30, 1e30);
      Eigen::MatrixXf W(rows.size(), rows.isEmpty() ? 0 : rows[0].toArray().size());
      for (int i = 0; i < rows.size(); ++i) {
        const QJsonArray row = rows[i].toArray();
        if (row.size() != W.cols()) layer.fail("W", "rows have different lengths");
        for (int j = 0; j < row.size(); ++j) {
          if (!row[j].isDouble()) layer.fail("W", "entries must be numbers");
          W(i, j) = static_cast<float>(row[j].toDouble());
        }
      }
      if (b.size() != W.rows()) layer.fail("b", "size must equal the rows of W");
      w.W.push_back(W);
      w.b.push_back(b.cast<float>());
      layer.finish();
    }
    net.finish();
    p.network = w;
  }
  state.finish();
  if (state.has("network") && !state.has("x0_m"))
    state.fail("x0_m",
               "is missing: a trained network predicts around the x0 it was trained at "
               "(write the x0_m of its run, or remove state.network to train anew)");
}

QJsonObject stateToJson(const Project& p) {
  QJsonObject state;
  if (!p.dataset.samples.empty() || p.network)
    state.insert("x0_m", toJsonArray(Eigen::VectorXd(p.x0_m)));
  QJsonArray data;
  for (const Sample& s : p.dataset.samples) {
    QJsonObject o{{"u", toJsonArray(s.u)},
                  {"u_policy", toJsonArray(s.u_policy)},
                  {"x", toJsonArray(s.x)},
                  {"x_ref", toJsonArray(s.x_ref)},
                  {"usable", s.usable},
                  {"noisy", s.noisy},
                  {"settle_time_s", s.settle_time_s}};
    if (!s.failure.empty()) o.insert("failure", QString::fromStdString(s.failure));
    data.append(o);
  }
  if (!data.isEmpty()) state.insert("dataset", data);
  if (p.network) {
    QJsonArray layers;
    for (size_t l = 0; l < p.network->W.size(); ++l)
      layers.append(
          QJsonObject{{"W", matrixToJson(p.network->W[l])},
                      {"b", toJsonArray(Eigen::VectorXd(p.network->b[l].cast<double>()))}});
    state.insert("network", QJsonObject{{"layers", layers}});
  }
  return state;
}

std::vector<HistoryEntry> historyFromJson(JsonReader& r) {
  std::vector<HistoryEntry> out;
  const QJsonArray history = r.array("history");
  for (int i = 0; i < history.size(); ++i) {
    JsonReader h = r.element(history, i, "history");
    HistoryEntry e;
    e.samples = h.integer("samples", 0, 0, 100000000);
    e.event = h.string("event", "");
    e.grid_mean_error_mm = h.number("grid_mean_error_mm", 0.0, 0.0, kBig);
    e.grid_sd_error_mm = h.number("grid_sd_error_mm", 0.0, 0.0, kBig);
    e.grid_mean_stimulation = h.number("grid_mean_stimulation", 0.0, 0.0, 1.0);
    e.note = h.string("note", "");
    h.finish();
    out.push_back(e);
  }
  return out;
}

QJsonArray historyToJson(const std::vector<HistoryEntry>& entries) {
  QJsonArray history;
  for (const HistoryEntry& e : entries)
    history.append(QJsonObject{{"samples", e.samples},
                               {"event", QString::fromStdString(e.event)},
                               {"grid_mean_error_mm", e.grid_mean_error_mm},
                               {"grid_sd_error_mm", e.grid_sd_error_mm},
                               {"grid_mean_stimulation", e.grid_mean_stimulation},
                               {"note", QString::fromStdString(e.note)}});
  return history;
}

}  // namespace eq
