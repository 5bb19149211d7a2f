#include "core/base/json_text_scan.h"

#include <QString>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <set>

namespace eq {

// control characters escaped, at most `max_chars` characters kept (for keys and messages)
std::string printableText(const std::string& text, size_t max_chars) {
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
  if (shown < text.size()) out += "... (" + std::to_string(text.size()) + " characters)";
  return out;
}

// a key as a path segment: plain names and "name[3]" as they are, anything else quoted (a key
// with spaces, dots or control characters; at most 80 characters of it)
std::string jsonKeySegment(const std::string& key) {
  size_t i = 0;
  const auto letter = [](char c) {
    return std::isalpha(static_cast<unsigned char>(c)) || c == '_';
  };
  const auto digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
  bool plain = !key.empty() && letter(key[0]);
  for (i = 1; plain && i < key.size() && key[i] != '['; ++i)
    plain = letter(key[i]) || digit(key[i]);
  while (plain && i < key.size()) {  // "[digits]" suffixes
    if (key[i] != '[') plain = false;
    size_t j = i + 1;
    while (j < key.size() && digit(key[j])) ++j;
    plain = plain && j > i + 1 && j < key.size() && key[j] == ']';
    i = j + 1;
  }
  if (plain) return key;
  std::string shown = printableText(key.substr(0, 80), 80);
  for (char& c : shown)
    if (c == '\'') c = '"';
  return "'" + shown + (key.size() > 80 ? "...'" : "'");
}

namespace {

// A scanner over the raw JSON text that only follows the structure: keys per object (to find
// duplicates), NUL bytes, depth. Anything malformed stops it quietly; QJsonDocument reports it.
class JsonTextScanner {
 public:
  JsonTextScanner(const QByteArray& text, int max_depth) : t_(text), max_depth_(max_depth) {}
  struct Stop {};   // malformed: leave it to QJsonDocument
  struct Found {};  // issue_ holds the problem
  JsonTextIssue run() {
    try {
      const int nul = t_.indexOf('\0');
      if (nul >= 0) found(JsonTextIssue::Kind::NulByte, "", nul);
      value("", 0);
    } catch (const Stop&) {
      return {};
    } catch (const Found&) {
    }
    return issue_;
  }

 private:
  [[noreturn]] void found(JsonTextIssue::Kind kind, const std::string& path, int byte) {
    issue_ = {kind, path, byte};
    throw Found{};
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
    if (depth > max_depth_) found(JsonTextIssue::Kind::TooDeep, path, i_);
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
        const std::string name = jsonKeySegment(key.toStdString());
        const std::string where = path.empty() ? name : path + "." + name;
        if (!keys.insert(key).second) found(JsonTextIssue::Kind::DuplicateKey, where, key_offset);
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
  const int max_depth_;
  int i_{0};
  JsonTextIssue issue_;
};

}  // namespace

JsonTextIssue scanJsonText(const QByteArray& text, int max_depth) {
  return JsonTextScanner(text, max_depth).run();
}

}  // namespace eq
