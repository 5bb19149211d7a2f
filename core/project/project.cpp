// A project file as a whole: the top level (format, version, name, seed), the sections in order
// (one file each, project_sections.h), loading, saving and `--set`.
#include "core/project/project.h"

#include <QFile>
#include <QJsonDocument>
#include <QStringList>
#include <functional>

#include "core/project/atomic_file.h"
#include "core/project/project_checks.h"
#include "core/project/project_sections.h"
#include "core/project/project_settings.h"

namespace eq {

Project projectFromJson(const QJsonObject& root, const std::string& file) {
  JsonReader r(root, file, "");
  const std::string format = r.string("format", "");
  if (format != kProjectFormat) r.fail("format", "must be \"" + std::string(kProjectFormat) + "\"");
  const int version = r.integer("schema_version", 0, 0, 1000000);
  if (version > kProjectSchemaVersion)
    r.fail("schema_version", std::to_string(version) + " is newer than this Equilibria reads (" +
                                 std::to_string(kProjectSchemaVersion) + "); update Equilibria");
  if (version < 1) r.fail("schema_version", "is missing or below 1");
  Project p;
  p.name = r.string("name", "untitled");
  p.description = r.string("description", "");
  p.seed = r.seed("seed", 1);
  const int m = plantFromJson(r.object("plant"), p);
  p.babbling.seed = p.seed;
  p.babbling.policy = policyFromJson(r.object("policy"), m);
  p.babbling.model = modelFromJson(r.object("model"));
  babblingFromJson(r.object("babbling"), p.babbling);
  p.evaluation = evaluationFromJson(r.object("evaluation"), m);
  stateFromJson(r.object("state"), m, p);
  p.history = historyFromJson(r);
  r.finish();
  validateProject(p, file);
  return p;
}

QJsonObject projectToJson(const Project& p) {
  QJsonObject root{{"format", kProjectFormat},
                   {"schema_version", kProjectSchemaVersion},
                   {"name", QString::fromStdString(p.name)},
                   {"description", QString::fromStdString(p.description)},
                   {"seed", static_cast<double>(p.seed)},
                   {"plant", plantToJson(p)},
                   {"policy", policyToJson(p.babbling.policy)},
                   {"model", modelToJson(p.babbling.model)},
                   {"babbling", babblingToJson(p.babbling)},
                   {"evaluation", evaluationToJson(p.evaluation)}};
  const QJsonObject state = stateToJson(p);
  if (!state.isEmpty()) root.insert("state", state);
  const QJsonArray history = historyToJson(p.history);
  if (!history.isEmpty()) root.insert("history", history);
  return root;
}

Project parseProject(const QByteArray& text, const std::string& file) {
  checkJsonText(text, file);  // duplicate keys, NUL bytes: QJsonDocument accepts them silently
  QJsonParseError err;
  const QJsonDocument doc = QJsonDocument::fromJson(text, &err);
  if (err.error != QJsonParseError::NoError)
    throw ProjectError(file + ": malformed JSON at byte " + std::to_string(err.offset) + ": " +
                       err.errorString().toStdString());
  if (!doc.isObject()) throw ProjectError(file + ": the top level must be a JSON object");
  return projectFromJson(doc.object(), file);
}

Project loadProject(const std::string& path) {
  QFile f(QString::fromStdString(path));
  if (!f.exists()) throw ProjectError(path + ": file not found");
  if (!f.open(QIODevice::ReadOnly))
    throw ProjectError(path + ": cannot be read (" + f.errorString().toStdString() + ")");
  const QByteArray text = f.readAll();
  if (f.error() != QFileDevice::NoError)
    throw ProjectError(path + ": cannot be read (" + f.errorString().toStdString() + ")");
  return parseProject(text, path);
}

void saveProject(const Project& p, const std::string& path) {
  writeFileAtomically(path, QJsonDocument(projectToJson(p)).toJson(QJsonDocument::Indented));
}

Project applyOverride(const Project& p, const std::string& assignment, const std::string& file) {
  const size_t eqpos = assignment.find('=');
  if (eqpos == std::string::npos || eqpos == 0)
    throw ProjectError("--set " + assignment + ": expected key=value (e.g. policy.lambda=0)");
  const QStringList keys = QString::fromStdString(assignment.substr(0, eqpos)).split('.');
  const QString text = QString::fromStdString(assignment.substr(eqpos + 1));
  // a tabled setting is parsed as its table says (a list may be one number); any other key
  // takes a number, true/false, a comma list of numbers, or a string
  QJsonValue value;
  if (const ProjectSetting* setting = findProjectSetting(keys.join('.').toStdString())) {
    std::string error;
    value = parseSettingValue(*setting, text, &error);
    if (value.isUndefined()) throw ProjectError("--set " + assignment + ": " + error);
  } else {
    bool ok = false;
    const double d = text.toDouble(&ok);
    if (ok)
      value = d;
    else if (text == "true" || text == "false")
      value = text == "true";
    else if (text.contains(',')) {
      QJsonArray a;
      for (const QString& part : text.split(',')) {
        const double v = part.toDouble(&ok);
        if (!ok)
          throw ProjectError("--set " + assignment + ": '" + part.toStdString() +
                             "' is not a number");
        a.append(v);
      }
      value = a;
    } else
      value = text;
  }
  return projectFromJson(withJsonValueAt(projectToJson(p), keys, value),
                         file + " (with --set " + assignment + ")");
}

}  // namespace eq
