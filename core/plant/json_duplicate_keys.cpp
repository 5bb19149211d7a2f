#include "core/plant/json_duplicate_keys.h"

#include <set>

namespace eq {
namespace {

// a recursive scan of text that already parsed as JSON (so no syntax checks here)
class DuplicateScan {
 public:
  explicit DuplicateScan(const std::string& s) : s_(s) {}
  std::string run() {
    value("");
    return found_;
  }

 private:
  void space() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' ||
                              s_[i_] == '\r'))
      ++i_;
  }
  // the raw text of a string (escapes kept: two spellings of one key are not caught, which
  // no honest writer produces)
  std::string string() {
    const std::size_t start = ++i_;
    while (i_ < s_.size() && s_[i_] != '"') i_ += s_[i_] == '\\' ? 2 : 1;
    return s_.substr(start, (i_++) - start);
  }
  void value(const std::string& path) {
    space();
    if (i_ >= s_.size() || !found_.empty()) return;
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      std::set<std::string> keys;
      for (space(); i_ < s_.size() && s_[i_] != '}' && found_.empty(); space()) {
        if (s_[i_] == ',') {
          ++i_;
          continue;
        }
        const std::string key = string();
        const std::string key_path = path.empty() ? key : path + "." + key;
        if (!keys.insert(key).second) {
          found_ = key_path;
          return;
        }
        space();
        ++i_;  // ':'
        value(key_path);
      }
      ++i_;
    } else if (c == '[') {
      ++i_;
      int index = 0;
      for (space(); i_ < s_.size() && s_[i_] != ']' && found_.empty(); space()) {
        if (s_[i_] == ',') {
          ++i_;
          ++index;
          continue;
        }
        value(path + "[" + std::to_string(index) + "]");
      }
      ++i_;
    } else if (c == '"') {
      string();
    } else {
      while (i_ < s_.size() && std::string(",}] \t\n\r").find(s_[i_]) == std::string::npos)
        ++i_;
    }
  }

  const std::string& s_;
  std::size_t i_{0};
  std::string found_;
};

}  // namespace

std::string firstDuplicateJsonKey(const std::string& json) { return DuplicateScan(json).run(); }

}  // namespace eq
