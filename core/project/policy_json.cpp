// Project section "policy" (PolicyConfig, policyFields()).
#include "core/project/field_json.h"
#include "core/project/project_sections.h"

namespace eq {

PolicyConfig policyFromJson(JsonReader r, int m) {
  PolicyConfig p;
  // defaults that depend on the plant's control count
  p.weight_diag = Eigen::VectorXd::Ones(m);
  p.u0 = Eigen::VectorXd::Constant(m, 0.1);
  p.u_min = Eigen::VectorXd::Zero(m);
  p.u_max = Eigen::VectorXd::Ones(m);
  readFields(r, policyFields(), p, m);
  r.finish();
  for (int i = 0; i < m; ++i)
    if (p.u_min[i] > p.u_max[i]) r.fail("u_min", "entry " + std::to_string(i) + " exceeds u_max");
  return p;
}

QJsonObject policyToJson(const PolicyConfig& p) { return fieldsToJson(policyFields(), p); }

}  // namespace eq
