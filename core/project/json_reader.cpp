#include "core/project/json_reader.h"

#include "core/base/json_text_scan.h"
#include "core/base/number_text.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace eq {
namespace {
constexpr auto fmt = &numberText;
std::string range(double min, double max) {
  return "allowed range [" + fmt(min) + ", " + fmt(max) + "]";
}
}  // namespace

void checkJsonText(const QByteArray& text, const std::string& file) {
  const JsonTextIssue issue = scanJsonText(text, kMaxJsonDepth);
  const std::string at = "byte " + std::to_string(issue.byte);
  switch (issue.kind) {
    case JsonTextIssue::Kind::None:
      return;
    case JsonTextIssue::Kind::NulByte:
      throw ProjectError(file + ": " + at + ": NUL byte (a project file is UTF-8 text)");
    case JsonTextIssue::Kind::TooDeep:
      throw ProjectError(file + ": " + at + ": nested deeper than " +
                         std::to_string(kMaxJsonDepth) + " levels");
    case JsonTextIssue::Kind::DuplicateKey:
      throw ProjectError(file + ": " + issue.path + ": given twice in one object (second at " + at +
                         "); keep one");
  }
}

std::string quoteForMessage(const std::string& text, size_t max_chars) {
  if (text.size() <= max_chars) return "'" + printableText(text, max_chars) + "'";
  return "'" + printableText(text.substr(0, max_chars), max_chars) + "...' (" +
         std::to_string(text.size()) + " characters)";
}

JsonReader::JsonReader(QJsonObject object, std::string file, std::string path)
    : object_(std::move(object)), file_(std::move(file)), path_(std::move(path)) {}

std::string JsonReader::where(const std::string& key) const {
  return path_.empty() ? jsonKeySegment(key) : path_ + "." + jsonKeySegment(key);
}

void JsonReader::fail(const std::string& key, const std::string& problem) const {
  // keys and problems may carry text from the file: escaped and bounded
  throw ProjectError(file_ + ": " + printableText(where(key), 240) + ": " +
                     printableText(problem, 400));
}

bool JsonReader::has(const char* key) const { return object_.contains(key); }
bool JsonReader::hasArray(const char* key) const { return object_.value(key).isArray(); }

QJsonValue JsonReader::take(const char* key) {
  used_.insert(QString(key));
  return object_.value(key);
}

double JsonReader::number(const char* key, double fallback, double min, double max) {
  const QJsonValue v = take(key);
  if (v.isUndefined()) return fallback;
  if (!v.isDouble()) fail(key, "must be a number, " + range(min, max));
  const double d = v.toDouble();
  if (!std::isfinite(d) || d < min || d > max)
    fail(key, fmt(d) + " is out of range (" + range(min, max) + ")");
  return d;
}

double JsonReader::requiredNumber(const char* key, double min, double max) {
  if (!has(key)) fail(key, "is missing (a number, " + range(min, max) + ")");
  return number(key, 0.0, min, max);
}

int JsonReader::integer(const char* key, int fallback, int min, int max) {
  const QJsonValue v = take(key);
  if (v.isUndefined()) return fallback;
  const double d = v.toDouble(std::nan(""));
  if (!v.isDouble() || d != std::floor(d)) fail(key, "must be an integer, " + range(min, max));
  if (d < min || d > max) fail(key, fmt(d) + " is out of range (" + range(min, max) + ")");
  return static_cast<int>(d);
}

std::uint64_t JsonReader::seed(const char* key, std::uint64_t fallback) {
  const QJsonValue v = take(key);
  if (v.isUndefined()) return fallback;
  const double d = v.toDouble(-1.0);
  // seeds are stored as JSON numbers: keep them exactly representable
  if (!v.isDouble() || d < 0 || d > 9007199254740992.0 || d != std::floor(d))
    fail(key, "must be an integer in [0, 2^53]");
  return static_cast<std::uint64_t>(d);
}

bool JsonReader::boolean(const char* key, bool fallback) {
  const QJsonValue v = take(key);
  if (v.isUndefined()) return fallback;
  if (!v.isBool()) fail(key, "must be true or false");
  return v.toBool();
}

std::string JsonReader::string(const char* key, const std::string& fallback,
                               const std::vector<std::string>& allowed) {
  const QJsonValue v = take(key);
  if (v.isUndefined()) return fallback;
  if (!v.isString()) fail(key, "must be a string");
  const std::string s = v.toString().toStdString();
  if (!allowed.empty()) {
    bool ok = false;
    std::string list;
    for (const std::string& a : allowed) {
      ok = ok || a == s;
      list += (list.empty() ? "" : ", ") + a;
    }
    if (!ok) fail(key, quoteForMessage(s) + " is not one of: " + list);
  }
  return s;
}

Eigen::VectorXd JsonReader::vector(const char* key, const Eigen::VectorXd& fallback, int size,
                                   double min, double max) {
  const QJsonValue v = take(key);
  if (v.isUndefined()) return fallback;
  if (!v.isArray()) fail(key, "must be an array of numbers");
  const QJsonArray a = v.toArray();
  if (size >= 0 && a.size() != size)
    fail(key, "has " + std::to_string(a.size()) + " entries, expected " + std::to_string(size));
  Eigen::VectorXd out(a.size());
  for (int i = 0; i < a.size(); ++i) {
    if (!a[i].isDouble())
      fail(std::string(key) + "[" + std::to_string(i) + "]", "must be a number");
    out[i] = a[i].toDouble();
    if (!std::isfinite(out[i]) || out[i] < min || out[i] > max)
      fail(std::string(key) + "[" + std::to_string(i) + "]",
           fmt(out[i]) + " is out of range (" + range(min, max) + ")");
  }
  return out;
}

std::vector<int> JsonReader::intVector(const char* key, const std::vector<int>& fallback, int min,
                                       int max) {
  if (!has(key)) {
    take(key);
    return fallback;
  }
  const Eigen::VectorXd v = vector(key, Eigen::VectorXd(), -1, min, max);
  std::vector<int> out;
  for (int i = 0; i < v.size(); ++i) {
    if (v[i] != std::floor(v[i]))
      fail(std::string(key) + "[" + std::to_string(i) + "]", "must be an integer");
    out.push_back(static_cast<int>(v[i]));
  }
  return out;
}

JsonReader JsonReader::object(const char* key) {
  const QJsonValue v = take(key);
  if (!v.isUndefined() && !v.isObject()) fail(key, "must be an object");
  return JsonReader(v.toObject(), file_, where(key));
}

QJsonArray JsonReader::array(const char* key) {
  const QJsonValue v = take(key);
  if (v.isUndefined()) return {};
  if (!v.isArray()) fail(key, "must be an array");
  return v.toArray();
}

JsonReader JsonReader::element(const QJsonArray& a, int index, const char* key) {
  const std::string name = std::string(key) + "[" + std::to_string(index) + "]";
  if (!a[index].isObject()) fail(name, "must be an object");
  return JsonReader(a[index].toObject(), file_, where(name));
}

void JsonReader::finish() const {
  for (auto it = object_.begin(); it != object_.end(); ++it)
    if (!used_.count(it.key()))
      fail(it.key().toStdString(), "unknown field (misspelt? see docs/project-format.md)");
}

}  // namespace eq
