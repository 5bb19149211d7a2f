#include "core/project/json_reader.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace eq {
namespace {
std::string fmt(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}
std::string range(double min, double max) { return "allowed range [" + fmt(min) + ", " + fmt(max) + "]"; }

// control characters escaped, at most `max_chars` characters kept (for keys and messages)
std::string printable(const std::string& text, size_t max_chars) {
  std::string out;
  size_t shown = 0;
  for (size_t i = 0; i < text.size() && shown < max_chars; ++i, ++shown) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += text[i];
    }
  }
  if (shown < text.size())
    out += "... (" + std::to_string(text.size()) + " characters)";
  return out;
}

// a key as a path segment: plain names and "name[3]" as they are, anything else quoted (a key
// with spaces, dots or control characters; at most 80 characters of it)
std::string keySegment(const std::string& key) {
  size_t i = 0;
  const auto letter = [](char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; };
  const auto digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
  bool plain = !key.empty() && letter(key[0]);
  for (i = 1; plain && i < key.size() && key[i] != '['; ++i) plain = letter(key[i]) || digit(key[i]);
  while (plain && i < key.size()) {  // "[digits]" suffixes
    if (key[i] != '[') plain = false;
    size_t j = i + 1;
    while (j < key.size() && digit(key[j])) ++j;
    plain = plain && j > i + 1 && j < key.size() && key[j] == ']';
    i = j + 1;
  }
  if (plain) return key;
  std::string shown = printable(key.substr(0, 80), 80);
  for (char& c : shown)
    if (c == '\'') c = '"';
  return "'" + shown + (key.size() > 80 ? "...'" : "'");
}

// A scanner over the raw JSON text that only follows the structure: keys per object (to find
// duplicates), NUL bytes, depth. Anything malformed stops it quietly; QJsonDocument reports it.
class JsonTextScanner {
 public:
  JsonTextScanner(const QByteArray& text, const std::string& file) : t_(text), file_(file) {}
  struct Stop {};  // malformed: leave it to QJsonDocument
  void run() {
    const int nul = t_.indexOf('\0');
    if (nul >= 0) fail("byte " + std::to_string(nul), "NUL byte (a project file is UTF-8 text)");
    value("", 0);
  }

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& problem) const {
    throw ProjectError(file_ + ": " + where + ": " + problem);
  }
  void ws() {
    while (i_ < t_.size() && (t_[i_] == ' ' || t_[i_] == '\t' || t_[i_] == '\n' || t_[i_] == '\r'))
      ++i_;
  }
  // a string at i_ (the opening quote), decoded enough to compare keys
  QString string() {
    QString out;
    ++i_;
    while (i_ < t_.size() && t_[i_] != '"') {
      if (t_[i_] == '\\') {
        if (i_ + 1 >= t_.size()) throw Stop{};
        const char e = t_[i_ + 1];
        if (e == 'u') {
          if (i_ + 5 >= t_.size()) throw Stop{};
          bool ok = false;
          const ushort code = QByteArray(t_.constData() + i_ + 2, 4).toUShort(&ok, 16);
          if (!ok) throw Stop{};
          out += QChar(code);
          i_ += 6;
          continue;
        }
        const char* from = "\"\\/bfnrt";
        const char* to = "\"\\/\b\f\n\r\t";
        const char* hit = std::strchr(from, e);
        if (!hit || !e) throw Stop{};
        out += QChar(to[hit - from]);
        i_ += 2;
        continue;
      }
      // copy a run of plain bytes as UTF-8
      int j = i_;
      while (j < t_.size() && t_[j] != '"' && t_[j] != '\\') ++j;
      out += QString::fromUtf8(t_.constData() + i_, j - i_);
      i_ = j;
    }
    if (i_ >= t_.size()) throw Stop{};
    ++i_;
    return out;
  }
  void value(const std::string& path, int depth) {
    if (depth > kMaxJsonDepth)
      fail("byte " + std::to_string(i_), "nested deeper than " + std::to_string(kMaxJsonDepth) +
                                             " levels");
    ws();
    if (i_ >= t_.size()) throw Stop{};
    const char c = t_[i_];
    if (c == '{') {
      ++i_;
      std::set<QString> keys;
      ws();
      if (i_ < t_.size() && t_[i_] == '}') {
        ++i_;
        return;
      }
      while (true) {
        ws();
        if (i_ >= t_.size() || t_[i_] != '"') throw Stop{};
        const int key_offset = i_;
        const QString key = string();
        const std::string name = keySegment(key.toStdString());
        const std::string where = path.empty() ? name : path + "." + name;
        if (!keys.insert(key).second)
          fail(where, "given twice in one object (second at byte " + std::to_string(key_offset) +
                          "); keep one");
        ws();
        if (i_ >= t_.size() || t_[i_] != ':') throw Stop{};
        ++i_;
        value(where, depth + 1);
        ws();
        if (i_ < t_.size() && t_[i_] == ',') {
          ++i_;
          continue;
        }
        if (i_ < t_.size() && t_[i_] == '}') {
          ++i_;
          return;
        }
        throw Stop{};
      }
    }
    if (c == '[') {
      ++i_;
      ws();
      if (i_ < t_.size() && t_[i_] == ']') {
        ++i_;
        return;
      }
      for (int index = 0;; ++index) {
        value(path + "[" + std::to_string(index) + "]", depth + 1);
        ws();
        if (i_ < t_.size() && t_[i_] == ',') {
          ++i_;
          continue;
        }
        if (i_ < t_.size() && t_[i_] == ']') {
          ++i_;
          return;
        }
        throw Stop{};
      }
    }
    if (c == '"') {
      string();
      return;
    }
    // a number, true, false or null
    const int start = i_;
    while (i_ < t_.size() && !std::strchr(",]} \t\n\r", t_[i_])) ++i_;
    if (i_ == start) throw Stop{};
  }

  const QByteArray& t_;
  const std::string& file_;
  int i_{0};
};

}  // namespace

void checkJsonText(const QByteArray& text, const std::string& file) {
  try {
    JsonTextScanner(text, file).run();
  } catch (const JsonTextScanner::Stop&) {
  }
}

std::string quoteForMessage(const std::string& text, size_t max_chars) {
  if (text.size() <= max_chars) return "'" + printable(text, max_chars) + "'";
  return "'" + printable(text.substr(0, max_chars), max_chars) + "...' (" +
         std::to_string(text.size()) + " characters)";
}

JsonReader::JsonReader(QJsonObject object, std::string file, std::string path)
    : object_(std::move(object)), file_(std::move(file)), path_(std::move(path)) {}

std::string JsonReader::where(const std::string& key) const {
  return path_.empty() ? keySegment(key) : path_ + "." + keySegment(key);
}

void JsonReader::fail(const std::string& key, const std::string& problem) const {
  // keys and problems may carry text from the file: escaped and bounded
  throw ProjectError(file_ + ": " + printable(where(key), 240) + ": " + printable(problem, 400));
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
  if (!std::isfinite(d) || d < min || d > max) fail(key, fmt(d) + " is out of range (" + range(min, max) + ")");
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
    if (!a[i].isDouble()) fail(std::string(key) + "[" + std::to_string(i) + "]", "must be a number");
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
    if (v[i] != std::floor(v[i])) fail(std::string(key) + "[" + std::to_string(i) + "]", "must be an integer");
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

QJsonArray toJsonArray(const Eigen::VectorXd& v) {
  QJsonArray a;
  for (int i = 0; i < v.size(); ++i) a.append(v[i]);
  return a;
}
QJsonArray toJsonArray(const std::vector<int>& v) {
  QJsonArray a;
  for (int x : v) a.append(x);
  return a;
}

}  // namespace eq
