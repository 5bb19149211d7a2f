// Project section "babbling" (BabblingConfig, "babbling.noise": NoiseConfig,
// "babbling.targets": TargetPathConfig).
#include "core/project/field_json.h"
#include "core/project/project_sections.h"

namespace eq {

void babblingFromJson(JsonReader r, BabblingConfig& b) {
  readFields(r, babblingFields(), b);
  JsonReader n = r.object("noise");
  NoiseConfig& c = b.noise;
  readFields(n, noiseFields(), c);
  n.finish();
  if (c.schedule_full_until > c.schedule_zero_at)
    n.fail("schedule_full_until", "must not exceed schedule_zero_at");
  JsonReader t = r.object("targets");
  TargetPathConfig& p = b.targets;
  p.shape = t.string("shape", p.shape, targetPathShapes());
  readFields(t, targetPathFields(), p);
  t.finish();
  r.finish();
}

QJsonObject babblingToJson(const BabblingConfig& b) {
  QJsonObject targets = fieldsToJson(targetPathFields(), b.targets);
  targets.insert("shape", QString::fromStdString(b.targets.shape));
  QJsonObject o = fieldsToJson(babblingFields(), b);
  o.insert("noise", fieldsToJson(noiseFields(), b.noise));
  o.insert("targets", targets);
  return o;
}

}  // namespace eq
