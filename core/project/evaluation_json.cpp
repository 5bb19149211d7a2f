// Project section "evaluation" (EvaluationConfig and its tables in core/eval/evaluation_config.h).
#include "core/project/field_json.h"
#include "core/project/project_sections.h"

namespace eq {

EvaluationConfig evaluationFromJson(JsonReader r, int m) {
  EvaluationConfig e;
  readFields(r, evaluationFields(), e);
  JsonReader s = r.object("stiffness");
  StiffnessModulationConfig& c = e.stiffness;
  c.delta_a = defaultStiffnessDirection(m);
  readFields(s, stiffnessModulationFields(), c, m);
  readFields(s, stiffnessProbeFields(), c.stiffness);
  JsonReader d = s.object("drift_free");
  readFields(d, driftFreeSwitchFields(), e);
  readFields(d, driftControlFields(), c.drift_control);
  d.finish();
  s.finish();
  JsonReader t = r.object("tracking");
  readFields(t, trackingFields(), e.tracking);
  t.finish();
  JsonReader st = r.object("stiffen");
  readFields(st, stiffenFields(), e.stiffen);
  st.finish();
  r.finish();
  return e;
}

QJsonObject evaluationToJson(const EvaluationConfig& e) {
  QJsonObject drift_free = fieldsToJson(driftFreeSwitchFields(), e);
  writeFields(drift_free, driftControlFields(), e.stiffness.drift_control);
  QJsonObject stiffness = fieldsToJson(stiffnessModulationFields(), e.stiffness);
  writeFields(stiffness, stiffnessProbeFields(), e.stiffness.stiffness);
  stiffness.insert("drift_free", drift_free);
  QJsonObject o = fieldsToJson(evaluationFields(), e);
  o.insert("stiffness", stiffness);
  o.insert("tracking", fieldsToJson(trackingFields(), e.tracking));
  o.insert("stiffen", fieldsToJson(stiffenFields(), e.stiffen));
  return o;
}

}  // namespace eq
