// Strict, path-tracking JSON field access for project files: every error names the file, the
// field path, the offending value and the allowed range (DESIGN.md §6).
#pragma once

#include <QByteArray>
#include <QJsonArray>
#include <QJsonObject>
#include <QString>
#include <Eigen/Core>

#include "core/base/json_arrays.h"  // toJsonArray, for the writers of project files
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace eq {

/// A project file problem: "file: field: problem (allowed range)".
class ProjectError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads fields of one JSON object. Unknown keys are reported by `finish()` so that typos in
/// hand-edited files do not pass silently.
class JsonReader {
 public:
  JsonReader(QJsonObject object, std::string file, std::string path);

  bool has(const char* key) const;
  double number(const char* key, double fallback, double min, double max);
  double requiredNumber(const char* key, double min, double max);
  int integer(const char* key, int fallback, int min, int max);
  std::uint64_t seed(const char* key, std::uint64_t fallback);
  bool boolean(const char* key, bool fallback);
  std::string string(const char* key, const std::string& fallback,
                     const std::vector<std::string>& allowed = {});
  /// Fixed-size or any-size (size < 0) numeric vector with element range.
  Eigen::VectorXd vector(const char* key, const Eigen::VectorXd& fallback, int size, double min,
                         double max);
  std::vector<int> intVector(const char* key, const std::vector<int>& fallback, int min, int max);
  JsonReader object(const char* key);  ///< missing -> empty object (all defaults)
  bool hasArray(const char* key) const;
  QJsonArray array(const char* key);
  JsonReader element(const QJsonArray& array, int index, const char* key);
  /// Throws on keys that were never read.
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;
  std::string where(const std::string& key) const;
  const QJsonObject& raw() const { return object_; }
  const std::string& file() const { return file_; }

 private:
  QJsonValue take(const char* key);
  QJsonObject object_;
  std::string file_, path_;
  std::set<QString> used_;
};

/// Checks the raw text of a JSON document for what QJsonDocument accepts silently: a key given
/// twice in one object (QJsonDocument keeps the last), a NUL byte, nesting deeper than
/// kMaxJsonDepth. Throws ProjectError "file: path.to.key: given twice (...)" or
/// "file: byte N: ...". Syntax errors are left to QJsonDocument (which names the byte offset).
void checkJsonText(const QByteArray& text, const std::string& file);
constexpr int kMaxJsonDepth = 256;

/// `text` for an error message: quoted, control characters (a NUL) escaped as \u00XX, and at
/// most `max_chars` characters of it (then "..." and the full length), so that a 10 MB value
/// is not echoed whole.
std::string quoteForMessage(const std::string& text, size_t max_chars = 80);

}  // namespace eq
