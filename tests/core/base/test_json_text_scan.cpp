// Tests for core/base/json_text_scan: the one raw-text scan of JSON that the project loader
// and the robot protocol share (duplicate keys with their path, NUL bytes, depth).
#include <QtTest>

#include "core/base/json_text_scan.h"

using namespace eq;
using Kind = JsonTextIssue::Kind;

class TestJsonTextScan : public QObject {
  Q_OBJECT
 private slots:
  void duplicateKeysAreFoundWithTheirPathAndOffset() {
    const QByteArray text = R"({"a": 1, "b": [{"c": 1}, {"c": 2, "c": 3}]})";
    const JsonTextIssue issue = scanJsonText(text);
    QCOMPARE(int(issue.kind), int(Kind::DuplicateKey));
    QCOMPARE(issue.path, std::string("b[1].c"));
    QCOMPARE(issue.byte, text.lastIndexOf("\"c\""));  // the second of the two
  }
  void keysInsideStringsAndEscapedQuotesAreNoDuplicates() {
    const QByteArray quoted = "{\"a\": {\"x\": 1}, \"b\": {\"x\": 1}, \"s\": \"\\\"a\\\": 1\"}";
    QCOMPARE(int(scanJsonText(quoted).kind), int(Kind::None));
    const QByteArray escaped = "{\"k\\\"\": 1, \"k\": 2}";
    QCOMPARE(int(scanJsonText(escaped).kind), int(Kind::None));
  }
  void keysAreComparedDecoded() {
    // "\u0061" is "a": the same key for every JSON reader
    const JsonTextIssue issue = scanJsonText(R"({"a": 1, "\u0061": 2})");
    QCOMPARE(int(issue.kind), int(Kind::DuplicateKey));
    QCOMPARE(issue.path, std::string("a"));
  }
  void oddKeysAreQuotedInThePath() {
    const JsonTextIssue issue = scanJsonText(R"({"a b": {"x": 1, "x": 2}})");
    QCOMPARE(issue.path, std::string("'a b'.x"));
  }
  void nulBytesAndDepthAreReported() {
    const QByteArray nul("{\"a\": \"x\0y\"}", 12);
    const JsonTextIssue n = scanJsonText(nul);
    QCOMPARE(int(n.kind), int(Kind::NulByte));
    QCOMPARE(n.byte, 8);
    const QByteArray deep = QByteArray(10, '[') + QByteArray(10, ']');
    QCOMPARE(int(scanJsonText(deep, 5).kind), int(Kind::TooDeep));
    QCOMPARE(int(scanJsonText(deep, 10).kind), int(Kind::None));
  }
  void malformedTextIsLeftToTheParser() {
    // malformed before the second "a": the parser names the byte, the scan says nothing
    QCOMPARE(int(scanJsonText(R"({"a": 1,, "a": 2})").kind), int(Kind::None));
    QCOMPARE(int(scanJsonText("{\"a\": \"unterminated").kind), int(Kind::None));
  }
};

QTEST_APPLESS_MAIN(TestJsonTextScan)
#include "test_json_text_scan.moc"
