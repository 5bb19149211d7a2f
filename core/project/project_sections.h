// The JSON of each section of a project file, one file per section (issue 15.7): policy_json,
// model_json, babbling_json, evaluation_json, plant_json, state_json. The fields of each come
// from the settings tables of their structs (core/base/field_table.h); what is written here by
// hand is what a table cannot say (choices, cross-field rules, defaults that depend on the
// plant). Internal to eq_project: the public entry points are in project.h.
#pragma once

#include <QJsonObject>

#include "core/project/json_reader.h"
#include "core/project/project.h"

namespace eq {

PolicyConfig policyFromJson(JsonReader r, int controls);
QJsonObject policyToJson(const PolicyConfig& p);

ModelSettings modelFromJson(JsonReader r);
QJsonObject modelToJson(const ModelSettings& s);

/// Reads "babbling" into `b` (whose policy, model and settle come from other sections).
void babblingFromJson(JsonReader r, BabblingConfig& b);
QJsonObject babblingToJson(const BabblingConfig& b);

EvaluationConfig evaluationFromJson(JsonReader r, int controls);
QJsonObject evaluationToJson(const EvaluationConfig& e);

/// Reads "plant" (every kind, and plant.connection) into `p`; returns the control count.
int plantFromJson(JsonReader plant, Project& p);
QJsonObject plantToJson(const Project& p);

/// Reads "state" (x0_m, dataset, network) into `p`, for a plant with `controls` controls.
void stateFromJson(JsonReader state, int controls, Project& p);
/// The "state" object; empty for a project without learned state.
QJsonObject stateToJson(const Project& p);
std::vector<HistoryEntry> historyFromJson(JsonReader& root);
QJsonArray historyToJson(const std::vector<HistoryEntry>& history);

}  // namespace eq
