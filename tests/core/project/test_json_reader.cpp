// Tests for core/project/json_reader: typed field access with ranges, unknown keys, and the raw
// text checks QJsonDocument does not make (duplicate keys, NUL bytes, depth); messages name
// the file and the field path and quote at most ~80 characters of a value.
#include <QJsonDocument>
#include <QtTest>

#include "core/project/json_reader.h"

using namespace eq;

namespace {
JsonReader reader(const char* json) {
  return JsonReader(QJsonDocument::fromJson(json).object(), "f.json", "section");
}
template <typename F>
QString errorOf(F&& f) {
  try {
    f();
  } catch (const ProjectError& e) {
    return QString::fromStdString(e.what());
  }
  return {};
}
QString textError(const QByteArray& text) {
  return errorOf([&] { checkJsonText(text, "f.json"); });
}
}  // namespace

class TestJsonReader : public QObject {
  Q_OBJECT
 private slots:
  void numbersAreRangeCheckedWithFileAndPath() {
    JsonReader r = reader(R"({"a": 2.5, "b": 7})");
    QCOMPARE(r.number("a", 0, 0, 10), 2.5);
    QCOMPARE(r.number("missing", 4.0, 0, 10), 4.0);
    const QString e = errorOf([&] { r.number("b", 0, 0, 5); });
    QVERIFY2(e.startsWith("f.json: section.b: 7 is out of range"), qPrintable(e));
    QVERIFY2(e.contains("allowed range [0, 5]"), qPrintable(e));
  }
  void integersRefuseFractionsAndStrings() {
    JsonReader r = reader(R"({"n": 2.5, "s": "3"})");
    QVERIFY(errorOf([&] { r.integer("n", 0, 0, 9); }).contains("section.n: must be an integer"));
    QVERIFY(errorOf([&] { r.integer("s", 0, 0, 9); }).contains("section.s: must be an integer"));
  }
  void unknownKeysAreReportedByFinish() {
    JsonReader r = reader(R"({"known": 1, "knwon": 2})");
    r.number("known", 0, 0, 9);
    const QString e = errorOf([&] { r.finish(); });
    QVERIFY2(e.contains("section.knwon: unknown field"), qPrintable(e));
  }
  void vectorsNameTheEntry() {
    JsonReader r = reader(R"({"v": [0.1, 2, 0.3]})");
    const QString e = errorOf([&] { r.vector("v", {}, 3, 0, 1); });
    QVERIFY2(e.contains("section.v[1]: 2 is out of range"), qPrintable(e));
    JsonReader r2 = reader(R"({"v": [0.1]})");
    QVERIFY(errorOf([&] { r2.vector("v", {}, 3, 0, 1); }).contains("has 1 entries, expected 3"));
  }
  void longValuesAreQuotedShort() {
    const std::string huge(10 * 1000 * 1000, 'x');
    const QByteArray json = "{\"shape\": \"" + QByteArray::fromStdString(huge) + "\"}";
    JsonReader r(QJsonDocument::fromJson(json).object(), "f.json", "targets");
    const QString e = errorOf([&] { r.string("shape", "star", {"star", "spiral"}); });
    QVERIFY2(e.size() < 300, qPrintable(e.left(400)));
    QVERIFY2(e.contains("(10000000 characters)"), qPrintable(e));
    QVERIFY(e.contains("is not one of: star, spiral"));
    const std::string q = quoteForMessage(std::string(100, 'y'));
    QCOMPARE(q, "'" + std::string(80, 'y') + "...' (100 characters)");
  }
  void aNulInAKeyDoesNotCutTheMessageShort() {
    // "\u0000" is valid JSON; the key reaches finish() as an unknown field
    JsonReader r = reader("{\"ab\\u0000cd\": 1}");
    const QString e = errorOf([&] { r.finish(); });
    QVERIFY2(e.contains("section.'ab\\u0000cd': unknown field"), qPrintable(e));
    QVERIFY(!e.contains(QChar(0)));
  }
  void duplicateKeysAreRefusedWithTheirPath() {
    QCOMPARE(textError(R"({"a": 1, "b": {"c": 2, "d": [ {"e": 1}, {"e": 2} ]}})"), QString());
    QString e = textError(R"({"a": 1, "a": 2})");
    QVERIFY2(e.startsWith("f.json: a: given twice"), qPrintable(e));
    e = textError(R"({"plant": {"muscles": [{"name": "EF"}, {"name": "EE", "name": "X"}]}})");
    QVERIFY2(e.startsWith("f.json: plant.muscles[1].name: given twice"), qPrintable(e));
    // an escaped spelling of the same key is the same key
    e = textError(R"({"seed": 1, "se\u0065d": 2})");
    QVERIFY2(e.contains("seed: given twice"), qPrintable(e));
  }
  void nulBytesAndDeepNestingAreRefusedWithTheOffset() {
    QByteArray text = "{\"a\": 1}";
    text.insert(3, '\0');
    QVERIFY2(textError(text).startsWith("f.json: byte 3: NUL byte"), qPrintable(textError(text)));
    const QByteArray deep =
        QByteArray(kMaxJsonDepth + 10, '[') + QByteArray(kMaxJsonDepth + 10, ']');
    QVERIFY2(textError(deep).contains("nested deeper than"), qPrintable(textError(deep)));
  }
  void malformedTextIsLeftToTheParser() {
    QCOMPARE(textError("{ not json"), QString());
    QCOMPARE(textError("{\"a\": [1, 2"), QString());
    QCOMPARE(textError(""), QString());
  }
};

QTEST_APPLESS_MAIN(TestJsonReader)
#include "test_json_reader.moc"
