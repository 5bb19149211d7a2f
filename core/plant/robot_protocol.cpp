#include "core/plant/robot_protocol.h"

#include "core/base/json_arrays.h"
#include "core/base/json_text_scan.h"
#include "core/base/number_text.h"
#include "core/plant/robot_socket.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <cmath>
#include <set>
#include <sstream>

namespace eq {
namespace {

constexpr auto fmt = &numberText;  // the one number format of messages (core/base)

// the commands, in the order of RobotRequest's alternatives
constexpr const char* kCommandNames[] = {"hello", "reset", "set", "read", "status", "stop"};

std::string knownCommands() {
  std::string list;
  for (const char* name : kCommandNames) list += (list.empty() ? "" : ", ") + std::string(name);
  return list;
}
constexpr double kTwoTo53 = 9007199254740992.0;

bool sameVector(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && (a.size() == 0 || a == b);
}

QJsonObject refusalObject(const RobotRefusal& r) {
  return {{"ok", false},
          {"error", robotErrorCode(r.error)},
          {"message", QString::fromStdString(r.message)}};
}

// ---- request fields: each getter refuses a missing field or a wrong type ---------------

class RequestFields {
 public:
  RequestFields(const QJsonObject& o, const char* cmd) : o_(o), cmd_(cmd) {}
  bool has(const char* key) {
    used_.insert(key);
    return o_.contains(key);
  }
  bool number(const char* key, double* out, RobotRefusal* r) {
    const QJsonValue v = o_.value(key);
    if (!v.isDouble()) return fail(robot_refusal::wrongType(cmd_, key, "a number"), r);
    *out = v.toDouble();
    return true;
  }
  bool requiredNumber(const char* key, double* out, RobotRefusal* r) {
    if (!has(key)) return fail(robot_refusal::missingField(cmd_, key, "a number"), r);
    return number(key, out, r);
  }
  bool string(const char* key, std::string* out, RobotRefusal* r) {
    const QJsonValue v = o_.value(key);
    if (!v.isString()) return fail(robot_refusal::wrongType(cmd_, key, "a string"), r);
    *out = v.toString().toStdString();
    return true;
  }
  bool numbers(const char* key, Eigen::VectorXd* out, RobotRefusal* r) {
    if (!has(key)) return fail(robot_refusal::missingField(cmd_, key, "an array of numbers"), r);
    const QJsonValue v = o_.value(key);
    if (!v.isArray()) return fail(robot_refusal::wrongType(cmd_, key, "an array of numbers"), r);
    const QJsonArray a = v.toArray();
    out->resize(a.size());
    for (int i = 0; i < a.size(); ++i) {
      if (!a[i].isDouble())
        return fail(robot_refusal::wrongType(cmd_, std::string(key) + "[" + std::to_string(i) + "]",
                                             "a number"),
                    r);
      (*out)[i] = a[i].toDouble();
    }
    return true;
  }
  // every key must have been asked for: a typo must not pass silently on a robot
  bool noOthers(RobotRefusal* r) const {
    for (auto it = o_.begin(); it != o_.end(); ++it)
      if (!used_.count(it.key().toStdString()))
        return fail(robot_refusal::unknownField(cmd_, it.key().toStdString()), r);
    return true;
  }
  static bool fail(RobotRefusal refusal, RobotRefusal* r) {
    *r = std::move(refusal);
    return false;
  }

 private:
  const QJsonObject& o_;
  const char* cmd_;
  std::set<std::string> used_{"cmd", "id"};
};

// a seed: a decimal string of at most 64 bits, or an integer JSON number below 2^53
bool parseSeed(const QJsonValue& v, std::uint64_t* seed) {
  if (v.isString()) {
    const std::string s = v.toString().toStdString();
    if (s.empty() || s.size() > 20) return false;
    std::uint64_t n = 0;
    for (char c : s) {
      if (c < '0' || c > '9') return false;
      const std::uint64_t digit = static_cast<std::uint64_t>(c - '0');
      if (n > (UINT64_MAX - digit) / 10) return false;  // would not fit in 64 bits
      n = n * 10 + digit;
    }
    *seed = n;
    return true;
  }
  const double d = v.toDouble(-1.0);
  if (!v.isDouble() || !(d >= 0.0) || !(d < kTwoTo53) || d != std::floor(d)) return false;
  *seed = static_cast<std::uint64_t>(d);
  return true;
}

bool decodeHello(const QJsonObject& o, RequestFields& f, RobotHello* h, RobotRefusal* r) {
  if (!f.has("version"))
    return RequestFields::fail(robot_refusal::missingField("hello", "version", "an integer"), r);
  const double version = o.value("version").toDouble(0.5);
  if (!o.value("version").isDouble() || version != std::floor(version) ||
      std::abs(version) >= kTwoTo53)
    return RequestFields::fail(robot_refusal::wrongType("hello", "version", "an integer"), r);
  h->version = static_cast<long long>(version);
  if (f.has("client") && !f.string("client", &h->client, r)) return false;
  if (f.has("watchdog_s") && !f.number("watchdog_s", &h->watchdog_s, r)) return false;
  return true;
}

bool decodeReset(const QJsonObject& o, RequestFields& f, RobotReset* m, RobotRefusal* r) {
  if (f.has("seed") && !parseSeed(o.value("seed"), &m->seed))
    return RequestFields::fail(robot_refusal::badSeed(), r);
  return true;
}

bool decodeSet(RequestFields& f, RobotSet* m, RobotRefusal* r) {
  return f.numbers("u", &m->u, r) && f.requiredNumber("hold_s", &m->hold_s, r);
}

// ---- reply fields: each getter names the field that is missing or wrong -----------------

class ReplyFields {
 public:
  explicit ReplyFields(const QJsonObject& o) : o_(o) {}
  bool number(const char* key, double* out, std::string* e) const {
    const QJsonValue v = o_.value(key);
    if (!v.isDouble() || !std::isfinite(v.toDouble()))
      return fail(std::string("'") + key + "' is not a finite number", e);
    *out = v.toDouble();
    return true;
  }
  bool optionalNumber(const char* key, double* out, std::string* e) const {
    return !o_.contains(key) || number(key, out, e);
  }
  bool boolean(const char* key, bool* out, std::string* e) const {
    if (!o_.value(key).isBool()) return fail(std::string("no '") + key + "' flag", e);
    *out = o_.value(key).toBool();
    return true;
  }
  bool optionalBoolean(const char* key, bool* out, std::string* e) const {
    return !o_.contains(key) || boolean(key, out, e);
  }
  bool optionalString(const char* key, std::string* out, std::string* e) const {
    if (!o_.contains(key)) return true;
    if (!o_.value(key).isString()) return fail(std::string("'") + key + "' is not a string", e);
    *out = o_.value(key).toString().toStdString();
    return true;
  }
  bool numbers(const char* key, Eigen::VectorXd* out, std::string* e) const {
    const QJsonValue v = o_.value(key);
    const std::string what = std::string("'") + key + "' must be an array of finite numbers";
    if (!v.isArray()) return fail(what, e);
    const QJsonArray a = v.toArray();
    out->resize(a.size());
    for (int i = 0; i < a.size(); ++i) {
      if (!a[i].isDouble() || !std::isfinite(a[i].toDouble())) return fail(what, e);
      (*out)[i] = a[i].toDouble();
    }
    return true;
  }
  bool integer(const QJsonValue& v, long long* out) const {
    const double d = v.toDouble(0.5);
    if (!v.isDouble() || d != std::floor(d) || std::abs(d) >= kTwoTo53) return false;
    *out = static_cast<long long>(d);
    return true;
  }
  static bool fail(const std::string& text, std::string* e) {
    if (e) *e = text;
    return false;
  }

 private:
  const QJsonObject& o_;
};

bool decodeChannels(const QJsonValue& v, const char* key, bool strict_order,
                    std::vector<RobotChannel>* out, std::string* e) {
  const QJsonArray a = v.toArray();
  if (!v.isArray() || a.isEmpty())
    return ReplyFields::fail(std::string("'") + key + "' must list at least one entry", e);
  for (int i = 0; i < a.size(); ++i) {
    const QJsonObject c = a[i].toObject();
    const QJsonValue lo = c.value("min"), hi = c.value("max");
    const bool ordered =
        strict_order ? lo.toDouble() < hi.toDouble() : lo.toDouble() <= hi.toDouble();
    if (!c.value("name").isString() || !lo.isDouble() || !hi.isDouble() ||
        !std::isfinite(lo.toDouble()) || !std::isfinite(hi.toDouble()) || !ordered)
      return ReplyFields::fail(std::string(key) + "[" + std::to_string(i) +
                                   "] needs a name and finite min " +
                                   (strict_order ? "< max" : "<= max"),
                               e);
    out->push_back({c.value("name").toString().toStdString(), lo.toDouble(), hi.toDouble()});
  }
  return true;
}

bool decodeHelloReply(const QJsonObject& o, RobotHelloReply* h, std::string* e) {
  const ReplyFields f(o);
  if (!f.integer(o.value("version"), &h->version))
    return ReplyFields::fail("'version' is not an integer", e);
  if (!f.optionalString("server", &h->server, e) || !f.optionalString("plant", &h->plant, e) ||
      !decodeChannels(o.value("controls"), "controls", false, &h->controls, e) ||
      !decodeChannels(o.value("observations"), "observations", true, &h->observations, e))
    return false;
  const int m = static_cast<int>(h->controls.size());
  for (const QJsonValue& v : o.value("antagonist_pairs").toArray()) {
    const QJsonArray p = v.toArray();
    long long a = -1, b = -1;
    if (p.size() != 2 || !f.integer(p[0], &a) || !f.integer(p[1], &b) || a < 0 || b < 0 || a >= m ||
        b >= m || a == b)
      return ReplyFields::fail("antagonist_pairs entries must be two different control indices", e);
    h->antagonist_pairs.emplace_back(static_cast<int>(a), static_cast<int>(b));
  }
  for (const QJsonValue& v : o.value("unpaired").toArray()) {
    long long k = -1;
    if (!f.integer(v, &k) || k < 0 || k >= m)
      return ReplyFields::fail("unpaired entries must be control indices", e);
    h->unpaired.push_back(static_cast<int>(k));
  }
  h->deterministic = false;
  return f.optionalBoolean("deterministic", &h->deterministic, e) &&
         f.optionalString("clock", &h->clock, e) &&
         f.optionalNumber("watchdog_s", &h->watchdog_s, e) &&
         f.optionalNumber("max_hold_s", &h->max_hold_s, e);
}

// one encoder per reply
QJsonObject toJson(const RobotHelloReply& h) {
  QJsonArray controls, observations, pairs, unpaired;
  for (const RobotChannel& c : h.controls)
    controls.append(
        QJsonObject{{"name", QString::fromStdString(c.name)}, {"min", c.min}, {"max", c.max}});
  for (const RobotChannel& c : h.observations)
    observations.append(
        QJsonObject{{"name", QString::fromStdString(c.name)}, {"min", c.min}, {"max", c.max}});
  for (const auto& [a, b] : h.antagonist_pairs) pairs.append(QJsonArray{a, b});
  for (int k : h.unpaired) unpaired.append(k);
  return {{"ok", true},
          {"version", static_cast<double>(h.version)},
          {"server", QString::fromStdString(h.server)},
          {"plant", QString::fromStdString(h.plant)},
          {"controls", controls},
          {"observations", observations},
          {"antagonist_pairs", pairs},
          {"unpaired", unpaired},
          {"deterministic", h.deterministic},
          {"clock", QString::fromStdString(h.clock)},
          {"watchdog_s", h.watchdog_s},
          {"max_hold_s", h.max_hold_s}};
}
QJsonObject toJson(const RobotResetReply& r) { return {{"ok", true}, {"t", r.t_s}}; }
QJsonObject toJson(const RobotSetReply& r) {
  QJsonObject o{{"ok", true}, {"t", r.t_s}, {"speed", r.speed_m_per_s}, {"ready", r.ready}};
  if (r.q_rad.size() > 0) o.insert("q", toJsonArray(r.q_rad));
  return o;
}
QJsonObject toJson(const RobotReadReply& r) {
  return {{"ok", true}, {"t", r.t_s}, {"x", toJsonArray(r.x_m)}};
}
QJsonObject toJson(const RobotStatusReply& r) {
  return {{"ok", true},
          {"t", r.t_s},
          {"u", toJsonArray(r.u)},
          {"speed", r.speed_m_per_s},
          {"ready", r.ready},
          {"stopped", r.stopped},
          {"watchdog_tripped", r.watchdog_tripped},
          {"controller", r.controller},
          {"watchdog_s", r.watchdog_s}};
}
QJsonObject toJson(const RobotStopReply& r) { return {{"ok", true}, {"stopped", r.stopped}}; }
QJsonObject toJson(const RobotRefusal& r) { return refusalObject(r); }

// one decoder per reply (the refusal is decoded by decodeRobotReply itself)
bool fromJson(const QJsonObject& o, RobotHelloReply* r, std::string* e) {
  return decodeHelloReply(o, r, e);
}
bool fromJson(const QJsonObject& o, RobotResetReply* r, std::string* e) {
  return ReplyFields(o).number("t", &r->t_s, e);
}
bool fromJson(const QJsonObject& o, RobotSetReply* r, std::string* e) {
  const ReplyFields f(o);
  if (!f.number("t", &r->t_s, e) || !f.number("speed", &r->speed_m_per_s, e) ||
      !f.boolean("ready", &r->ready, e))
    return false;
  r->q_rad.resize(0);
  return !o.contains("q") || f.numbers("q", &r->q_rad, e);
}
bool fromJson(const QJsonObject& o, RobotReadReply* r, std::string* e) {
  const ReplyFields f(o);
  return f.number("t", &r->t_s, e) && f.numbers("x", &r->x_m, e);
}
bool fromJson(const QJsonObject& o, RobotStatusReply* r, std::string* e) {
  const ReplyFields f(o);
  return f.number("t", &r->t_s, e) && f.numbers("u", &r->u, e) &&
         f.number("speed", &r->speed_m_per_s, e) && f.boolean("ready", &r->ready, e) &&
         f.boolean("stopped", &r->stopped, e) &&
         f.boolean("watchdog_tripped", &r->watchdog_tripped, e) &&
         f.boolean("controller", &r->controller, e) && f.number("watchdog_s", &r->watchdog_s, e);
}
bool fromJson(const QJsonObject& o, RobotStopReply* r, std::string* e) {
  return ReplyFields(o).boolean("stopped", &r->stopped, e);
}

// the JSON text of one object, or false with the reason
bool parseObject(const std::string& line, QJsonObject* out, std::string* error) {
  QJsonParseError err;
  const QJsonDocument doc =
      QJsonDocument::fromJson(QByteArray(line.data(), static_cast<int>(line.size())), &err);
  if (err.error != QJsonParseError::NoError) {
    *error = "malformed JSON at byte " + std::to_string(err.offset) + ": " +
             err.errorString().toStdString();
    return false;
  }
  if (!doc.isObject()) {
    *error = "not a JSON object";
    return false;
  }
  *out = doc.object();
  return true;
}

}  // namespace

// ---- refusal codes and texts ------------------------------------------------------------

const std::vector<RobotErrorInfo>& robotErrors() {
  static const std::vector<RobotErrorInfo> kErrors{
      {RobotError::Malformed, "malformed", "the line is not one JSON object"},
      {RobotError::UnknownCommand, "unknown_command", "`cmd` missing or not known"},
      {RobotError::Version, "version", "the client's protocol version is not served"},
      {RobotError::BadRequest, "bad_request",
       "a field is missing, unknown, repeated or of the wrong type, or no hello yet"},
      {RobotError::OutOfRange, "out_of_range", "a stimulation or hold time outside the limits"},
      {RobotError::Busy, "busy", "another connection controls the robot"},
      {RobotError::Stopped, "stopped", "an emergency stop is latched"},
      {RobotError::Watchdog, "watchdog", "the watchdog zeroed the stimulation"},
      {RobotError::Diverged, "diverged", "a simulated plant diverged on this step"},
      {RobotError::SolverFailed, "solver_failed", "a simulated plant's solver failed"},
  };
  return kErrors;
}

const char* robotErrorCode(RobotError error) {
  for (const RobotErrorInfo& e : robotErrors())
    if (e.error == error) return e.code;
  return "bad_request";
}

bool parseRobotError(const std::string& code, RobotError* error) {
  for (const RobotErrorInfo& e : robotErrors()) {
    if (code == e.code) {
      *error = e.error;
      return true;
    }
  }
  return false;
}

namespace robot_refusal {
RobotRefusal notJson(const std::string& parser_error) {
  return {RobotError::Malformed, parser_error};
}
RobotRefusal notAnObject() { return {RobotError::Malformed, "not a JSON object"}; }
RobotRefusal lineTooLong() {
  return {RobotError::Malformed,
          "line longer than " + std::to_string(kRobotMaxLineBytes) + " bytes"};
}
RobotRefusal duplicateKey(const std::string& key_path) {
  return {RobotError::BadRequest, "duplicate key '" + key_path + "'"};
}
RobotRefusal unknownCommand(const std::string& cmd) {
  return {RobotError::UnknownCommand,
          "unknown command '" + cmd + "' (known: " + knownCommands() + ")"};
}
RobotRefusal missingCommand() {
  return {RobotError::UnknownCommand,
          "'cmd' missing or not a string (known: " + knownCommands() + ")"};
}
RobotRefusal missingField(const char* cmd, const char* field, const char* type) {
  return {RobotError::BadRequest, std::string(cmd) + ": missing '" + field + "' (" + type + ")"};
}
RobotRefusal wrongType(const char* cmd, const std::string& field, const char* type) {
  return {RobotError::BadRequest, std::string(cmd) + ": '" + field + "' must be " + type};
}
RobotRefusal unknownField(const char* cmd, const std::string& field) {
  return {RobotError::BadRequest, std::string(cmd) + ": unknown field '" + field + "'"};
}
RobotRefusal badSeed() {
  return {RobotError::BadRequest,
          "reset: 'seed' must be a decimal string (64-bit) or an integer below 2^53"};
}
RobotRefusal helloFirst() { return {RobotError::BadRequest, "say hello first"}; }
RobotRefusal helloTwice() {
  return {RobotError::BadRequest, "hello: this connection has already said hello"};
}
RobotRefusal versionNotServed(long long asked) {
  return {RobotError::Version, "this server speaks version " +
                                   std::to_string(kRobotProtocolVersion) +
                                   ", the client asked for " + std::to_string(asked)};
}
RobotRefusal wrongControlCount(int expected, int got) {
  return {RobotError::BadRequest, "set: 'u' must have " + std::to_string(expected) +
                                      " entries, got " + std::to_string(got)};
}
RobotRefusal controlOutOfRange(int index, const std::string& name, double value, double min,
                               double max) {
  return {RobotError::OutOfRange, "u[" + std::to_string(index) + "] (" + name +
                                      ") = " + fmt(value) + " is outside [" + fmt(min) + ", " +
                                      fmt(max) + "]"};
}
RobotRefusal holdOutOfRange(double hold_s, double max_hold_s) {
  return {RobotError::OutOfRange,
          "hold_s = " + fmt(hold_s) + " is outside [0, " + fmt(max_hold_s) + "]"};
}
RobotRefusal busy() { return {RobotError::Busy, "another connection controls the robot"}; }
RobotRefusal stopped() {
  return {RobotError::Stopped, "emergency stop is latched (zero stimulation)"};
}
RobotRefusal watchdogTripped(double watchdog_s) {
  return {RobotError::Watchdog,
          "no message for " + fmt(watchdog_s) + " s: stimulation was set to zero; reset first"};
}
}  // namespace robot_refusal

// ---- requests ---------------------------------------------------------------------------

bool RobotSet::operator==(const RobotSet& o) const {
  return sameVector(u, o.u) && hold_s == o.hold_s;
}

const char* robotCommandName(const RobotRequest& request) { return kCommandNames[request.index()]; }

std::string encodeRobotRequest(const RobotRequest& request, const QJsonValue& id) {
  QJsonObject o{{"cmd", robotCommandName(request)}};
  if (!id.isUndefined()) o.insert("id", id);
  if (const auto* h = std::get_if<RobotHello>(&request)) {
    o.insert("version", static_cast<double>(h->version));
    if (!h->client.empty()) o.insert("client", QString::fromStdString(h->client));
    if (h->watchdog_s >= 0.0) o.insert("watchdog_s", h->watchdog_s);
  } else if (const auto* r = std::get_if<RobotReset>(&request)) {
    o.insert("seed", QString::number(static_cast<qulonglong>(r->seed)));
  } else if (const auto* s = std::get_if<RobotSet>(&request)) {
    o.insert("u", toJsonArray(s->u));
    o.insert("hold_s", s->hold_s);
  }
  return QJsonDocument(o).toJson(QJsonDocument::Compact).toStdString();
}

bool decodeRobotRequest(const std::string& line, RobotRequest* request, QJsonValue* id,
                        RobotRefusal* refusal) {
  *id = QJsonValue(QJsonValue::Undefined);
  QJsonObject o;
  std::string error;
  if (!parseObject(line, &o, &error)) {
    *refusal =
        error == "not a JSON object" ? robot_refusal::notAnObject() : robot_refusal::notJson(error);
    return false;
  }
  // JSON allows a key twice and readers disagree on which counts (Qt keeps the last): refused
  const JsonTextIssue issue = scanJsonText(QByteArray::fromStdString(line));
  const std::string duplicate =
      issue.kind == JsonTextIssue::Kind::DuplicateKey ? issue.path : std::string();
  if (duplicate != "id") *id = o.value("id");  // a repeated id is echoed by none of its copies
  if (!duplicate.empty()) {
    *refusal = robot_refusal::duplicateKey(duplicate);
    return false;
  }
  const QJsonValue cmd_value = o.value("cmd");
  if (!cmd_value.isString()) {
    *refusal = robot_refusal::missingCommand();
    return false;
  }
  const std::string cmd = cmd_value.toString().toStdString();
  const char* name = nullptr;
  for (const char* known : kCommandNames)
    if (cmd == known) name = known;
  if (!name) {
    *refusal = robot_refusal::unknownCommand(cmd);
    return false;
  }
  RequestFields f(o, name);
  bool ok = true;
  if (cmd == "hello") {
    RobotHello h;
    ok = decodeHello(o, f, &h, refusal);
    *request = h;
  } else if (cmd == "reset") {
    RobotReset r;
    ok = decodeReset(o, f, &r, refusal);
    *request = r;
  } else if (cmd == "set") {
    RobotSet s;
    ok = decodeSet(f, &s, refusal);
    *request = s;
  } else if (cmd == "read") {
    *request = RobotRead{};
  } else if (cmd == "status") {
    *request = RobotStatus{};
  } else {
    *request = RobotStop{};
  }
  return ok && f.noOthers(refusal);
}

// ---- replies ----------------------------------------------------------------------------

bool RobotHelloReply::operator==(const RobotHelloReply& o) const {
  return version == o.version && server == o.server && plant == o.plant && controls == o.controls &&
         observations == o.observations && antagonist_pairs == o.antagonist_pairs &&
         unpaired == o.unpaired && deterministic == o.deterministic && clock == o.clock &&
         watchdog_s == o.watchdog_s && max_hold_s == o.max_hold_s;
}
bool RobotSetReply::operator==(const RobotSetReply& o) const {
  return t_s == o.t_s && speed_m_per_s == o.speed_m_per_s && ready == o.ready &&
         sameVector(q_rad, o.q_rad);
}
bool RobotReadReply::operator==(const RobotReadReply& o) const {
  return t_s == o.t_s && sameVector(x_m, o.x_m);
}
bool RobotStatusReply::operator==(const RobotStatusReply& o) const {
  return t_s == o.t_s && sameVector(u, o.u) && speed_m_per_s == o.speed_m_per_s &&
         ready == o.ready && stopped == o.stopped && watchdog_tripped == o.watchdog_tripped &&
         controller == o.controller && watchdog_s == o.watchdog_s;
}

std::string encodeRobotReply(const RobotReply& reply, const QJsonValue& id) {
  QJsonObject o = std::visit([](const auto& r) { return toJson(r); }, reply);
  if (!id.isUndefined()) o.insert("id", id);
  return QJsonDocument(o).toJson(QJsonDocument::Compact).toStdString();
}

bool decodeRobotReply(const std::string& line, const RobotRequest& request, RobotReply* reply,
                      QJsonValue* id, std::string* error) {
  *id = QJsonValue(QJsonValue::Undefined);
  QJsonObject o;
  std::string e;
  if (!parseObject(line, &o, &e)) return ReplyFields::fail(e, error);
  *id = o.value("id");
  if (!o.value("ok").isBool()) return ReplyFields::fail("no 'ok' flag", error);
  if (!o.value("ok").toBool()) {
    RobotRefusal r;
    const std::string code = o.value("error").toString().toStdString();
    if (!parseRobotError(code, &r.error))
      return ReplyFields::fail("unknown error code '" + code + "'", error);
    r.message = o.value("message").toString().toStdString();
    *reply = r;
    return true;
  }
  // the reply type follows the request: the same alternative index
  bool ok = false;
  switch (request.index()) {
    case 0: {
      RobotHelloReply r;
      ok = fromJson(o, &r, &e);
      *reply = r;
      break;
    }
    case 1: {
      RobotResetReply r;
      ok = fromJson(o, &r, &e);
      *reply = r;
      break;
    }
    case 2: {
      RobotSetReply r;
      ok = fromJson(o, &r, &e);
      *reply = r;
      break;
    }
    case 3: {
      RobotReadReply r;
      ok = fromJson(o, &r, &e);
      *reply = r;
      break;
    }
    case 4: {
      RobotStatusReply r;
      ok = fromJson(o, &r, &e);
      *reply = r;
      break;
    }
    default: {
      RobotStopReply r;
      ok = fromJson(o, &r, &e);
      *reply = r;
      break;
    }
  }
  return ok || ReplyFields::fail(e, error);
}

}  // namespace eq
