// The one scan of raw JSON text for what QJsonDocument accepts silently (issue 15): a key given
// twice in one object (Qt keeps the last), a NUL byte, nesting deeper than a limit. The project
// loader (checkJsonText) and the robot protocol's codec (decodeRobotRequest) both use it.
// QtCore only; a library of its own (eq_json_text) so that eq_base stays free of Qt.
#pragma once

#include <QByteArray>
#include <string>

namespace eq {

/// The first problem the scan found, or kind None.
struct JsonTextIssue {
  enum class Kind { None, DuplicateKey, NulByte, TooDeep };
  Kind kind{Kind::None};
  std::string path;  ///< DuplicateKey: the key's path, e.g. "b[1].c" (odd keys quoted)
  int byte{-1};      ///< byte offset: of the second key, the NUL or the too-deep value
};

/// Scans `text`. Keys are compared after decoding their escapes ("\u0061" is "a"). Malformed
/// text stops the scan quietly (kind None): syntax errors are QJsonDocument's to report, with
/// the byte offset.
JsonTextIssue scanJsonText(const QByteArray& text, int max_depth = 256);

/// A key as a path segment: plain names and "name[3]" as they are, anything else quoted (a key
/// with spaces, dots or control characters; at most 80 characters of it).
std::string jsonKeySegment(const std::string& key);
/// `text` with control characters escaped as \u00XX and at most `max_chars` characters of it
/// (then "... (N characters)"), for messages that quote text from a file or a socket.
std::string printableText(const std::string& text, size_t max_chars);

}  // namespace eq
