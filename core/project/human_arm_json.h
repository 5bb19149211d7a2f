// JSON <-> HumanArmParams for project files (the model is data: arm-model.md as a file).
#pragma once

#include <QJsonObject>

#include "core/plant/human_arm_params.h"
#include "core/project/json_reader.h"

namespace eq {

/// Reads the "plant" object of a human-arm project. Missing optional fields take the defaults of
/// the bundled arm; muscles need at least name, max_isometric_force_N, optimal_fiber_length_m,
/// tendon_slack_length_m and path. Throws ProjectError naming file, field, value and range.
HumanArmParams humanArmFromJson(JsonReader& plant);
QJsonObject humanArmToJson(const HumanArmParams& p);

/// Settle options (shared by every plant kind).
SettleOptions settleFromJson(JsonReader& r, const SettleOptions& defaults);
QJsonObject settleToJson(const SettleOptions& s);

}  // namespace eq
