// The project file side of the setting tables (core/base/field_table.h): one reader and one
// writer for every table, so a range is checked where the table states it and nowhere else.
#pragma once

#include <QJsonObject>
#include <QJsonValue>
#include <vector>

#include "core/base/field_table.h"
#include "core/project/json_reader.h"

namespace eq {

/// Reads one field from `r` (missing: `fallback`), range-checked with the table's range; errors
/// name file, field path, value and range (JsonReader). `controls` sizes kPerControl lists.
std::vector<double> readFieldValues(JsonReader& r, const FieldInfo& f,
                                    const std::vector<double>& fallback, int controls);
/// The JSON value of one field (a number, true/false or an array).
QJsonValue fieldJsonValue(const FieldInfo& f, const std::vector<double>& values);

/// Reads every field of `table` from `r` into `s` (a missing key keeps the member's value).
template <class S>
void readFields(JsonReader& r, const std::vector<Field<S>>& table, S& s, int controls = -1) {
  for (const Field<S>& f : table) f.set(s, readFieldValues(r, f, f.values(s), controls));
}

/// Writes every field of `table` of `s` into `o`.
template <class S>
void writeFields(QJsonObject& o, const std::vector<Field<S>>& table, const S& s) {
  for (const Field<S>& f : table) {
    const std::vector<double> v = f.values(s);
    if (f.omit_empty && v.empty()) continue;
    o.insert(f.key, fieldJsonValue(f, v));
  }
}
template <class S>
QJsonObject fieldsToJson(const std::vector<Field<S>>& table, const S& s) {
  QJsonObject o;
  writeFields(o, table, s);
  return o;
}

/// Reads each group of `groups` from the object of its key under `r` (unknown keys refused).
template <class S>
void readGroups(JsonReader& r, const std::vector<FieldGroup<S>>& groups, S& s) {
  for (const FieldGroup<S>& g : groups) {
    JsonReader sub = r.object(g.key);
    readFields(sub, g.fields, s);
    sub.finish();
  }
}
template <class S>
void writeGroups(QJsonObject& o, const std::vector<FieldGroup<S>>& groups, const S& s) {
  for (const FieldGroup<S>& g : groups) o.insert(g.key, fieldsToJson(g.fields, s));
}

}  // namespace eq
