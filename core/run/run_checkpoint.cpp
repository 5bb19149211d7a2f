#include "core/run/run_checkpoint.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonDocument>
#include <QJsonObject>
#include <QStringList>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <thread>

#include "core/project/atomic_file.h"

namespace eq {
namespace {

// The payload is written in the machine's byte order and read back only by the same kind of
// build (the same bits are promised on one machine kind only); the header says which order.
static_assert(sizeof(float) == 4 && sizeof(double) == 8, "IEEE 754 binary32 / binary64 expected");
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
constexpr const char* kByteOrder = "little";
#else
constexpr const char* kByteOrder = "big";
#endif

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

QString hex32(std::uint32_t v) {
  char text[9];
  std::snprintf(text, sizeof text, "%08x", static_cast<unsigned>(v));
  return QString::fromLatin1(text, 8);
}

bool parseHex32(const QString& text, std::uint32_t* v) {
  const std::string s = text.toStdString();
  if (s.size() != 8) return false;
  const auto r = std::from_chars(s.data(), s.data() + 8, *v, 16);
  return r.ec == std::errc() && r.ptr == s.data() + 8;
}

// ---- the binary payload: fixed order, 4-character section tags as a check of the order ----

class Out {
 public:
  void tag(const char (&t)[5]) { raw(t, 4); }
  void u8(std::uint8_t v) { raw(&v, 1); }
  void u32(std::uint32_t v) { raw(&v, 4); }
  void i64(std::int64_t v) { raw(&v, 8); }
  void f64(double v) { raw(&v, 8); }
  void text(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s.data(), s.size());
  }
  void matrix(const Eigen::MatrixXf& m) {
    u32(static_cast<std::uint32_t>(m.rows()));
    u32(static_cast<std::uint32_t>(m.cols()));
    raw(m.data(), sizeof(float) * static_cast<std::size_t>(m.size()));
  }
  void vector(const Eigen::VectorXf& v) {
    u32(static_cast<std::uint32_t>(v.size()));
    raw(v.data(), sizeof(float) * static_cast<std::size_t>(v.size()));
  }
  void layers(const MlpWeights& w, std::size_t count) {
    for (std::size_t l = 0; l < count; ++l) {
      matrix(l < w.W.size() ? w.W[l] : Eigen::MatrixXf());
      vector(l < w.b.size() ? w.b[l] : Eigen::VectorXf());
    }
  }
  QByteArray bytes;

 private:
  void raw(const void* p, std::size_t n) {
    bytes.append(static_cast<const char*>(p), static_cast<int>(n));
  }
};

class In {
 public:
  In(const char* data, std::size_t size, const std::string& what)
      : p_(data), end_(data + size), what_(what) {}
  void tag(const char (&t)[5]) {
    char got[4];
    raw(got, 4);
    if (std::memcmp(got, t, 4) != 0)
      fail(std::string("section '") + t + "' expected, '" + std::string(got, 4) + "' found");
  }
  std::uint8_t u8() {
    std::uint8_t v;
    raw(&v, 1);
    return v;
  }
  std::uint32_t u32() {
    std::uint32_t v;
    raw(&v, 4);
    return v;
  }
  std::int64_t i64() {
    std::int64_t v;
    raw(&v, 8);
    return v;
  }
  double f64() {
    double v;
    raw(&v, 8);
    return v;
  }
  std::string text() {
    const std::uint32_t n = u32();
    need(n);
    std::string s(p_, n);
    p_ += n;
    return s;
  }
  Eigen::MatrixXf matrix() {
    const std::uint32_t rows = u32(), cols = u32();
    const std::uint64_t n = std::uint64_t(rows) * cols;
    need(n * sizeof(float));
    Eigen::MatrixXf m(rows, cols);
    raw(m.data(), sizeof(float) * n);
    return m;
  }
  Eigen::VectorXf vector() {
    const std::uint32_t n = u32();
    need(std::uint64_t(n) * sizeof(float));
    Eigen::VectorXf v(n);
    raw(v.data(), sizeof(float) * n);
    return v;
  }
  MlpWeights layers(std::uint32_t count) {
    MlpWeights w;
    for (std::uint32_t l = 0; l < count; ++l) {
      w.W.push_back(matrix());
      w.b.push_back(vector());
    }
    return w;
  }
  bool atEnd() const { return p_ == end_; }
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error(what_ + ": " + why);
  }

 private:
  void need(std::uint64_t n) const {
    if (n > static_cast<std::uint64_t>(end_ - p_)) fail("the state ends early");
  }
  void raw(void* out, std::uint64_t n) {
    need(n);
    if (n > 0) std::memcpy(out, p_, n);
    p_ += n;
  }
  const char* p_;
  const char* end_;
  std::string what_;
};

QByteArray encodePayload(const RunCheckpoint& c) {
  Out out;
  const ForwardModel::TrainingState& m = c.babbler.model;
  const std::size_t layers = m.weights.W.size();
  out.tag("MODL");
  out.u8(m.has_optimizer_state ? 1 : 0);
  out.u8(static_cast<std::uint8_t>(m.optimizer));
  out.i64(m.adam_steps);
  out.u32(static_cast<std::uint32_t>(layers));
  out.layers(m.weights, layers);
  out.layers(m.first_moment, layers);
  out.layers(m.second_moment, layers);
  out.tag("RNGS");
  out.text(c.babbler.noise_rng);
  out.text(c.babbler.train_rng);
  out.tag("TIME");
  const BabblingTimings& t = c.babbler.timings;
  out.f64(t.policy_s);
  out.f64(t.simulate_s);
  out.f64(t.train_s);
  out.i64(t.sample_epochs);
  out.i64(t.minibatch_steps);
  out.u32(static_cast<std::uint32_t>(t.policy_solve_s.size()));
  for (double s : t.policy_solve_s) out.f64(s);
  out.tag("ENGN");
  out.f64(c.evaluation_s);
  out.tag("END.");
  return out.bytes;
}

void decodePayload(In& in, RunCheckpoint* c) {
  ForwardModel::TrainingState& m = c->babbler.model;
  in.tag("MODL");
  m.has_optimizer_state = in.u8() != 0;
  const std::uint8_t kind = in.u8();
  if (kind > static_cast<std::uint8_t>(OptimizerKind::Adam)) in.fail("unknown optimiser kind");
  m.optimizer = static_cast<OptimizerKind>(kind);
  m.adam_steps = in.i64();
  const std::uint32_t layers = in.u32();
  m.weights = in.layers(layers);
  // unused moments are empty layers (ForwardModel::setTrainingState checks the shapes)
  m.first_moment = in.layers(layers);
  m.second_moment = in.layers(layers);
  in.tag("RNGS");
  c->babbler.noise_rng = in.text();
  c->babbler.train_rng = in.text();
  in.tag("TIME");
  BabblingTimings& t = c->babbler.timings;
  t.policy_s = in.f64();
  t.simulate_s = in.f64();
  t.train_s = in.f64();
  t.sample_epochs = in.i64();
  t.minibatch_steps = in.i64();
  const std::uint32_t solves = in.u32();
  t.policy_solve_s.resize(solves);
  for (double& s : t.policy_solve_s) s = in.f64();
  in.tag("ENGN");
  c->evaluation_s = in.f64();
  in.tag("END.");
  if (!in.atEnd()) in.fail("bytes after the end of the state");
}

// a test hook: EQ_CHECKPOINT_WRITE_DELAY_MS pauses each write this long with the temporary file
// half written, so that a test can kill the run inside a checkpoint write
int writeDelay_ms() {
  const char* text = std::getenv("EQ_CHECKPOINT_WRITE_DELAY_MS");
  return text ? std::atoi(text) : 0;
}

void writeCheckpointFile(const std::string& path, const QByteArray& bytes) {
  const int delay_ms = writeDelay_ms();
  if (delay_ms <= 0) {
    writeFileAtomically(path, bytes);
    return;
  }
  writeFileAtomically(path, [&](const std::string& temp) {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    const std::streamsize half = bytes.size() / 2;
    out.write(bytes.constData(), half);
    out.flush();
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    out.write(bytes.constData() + half, bytes.size() - half);
    out.flush();
    return static_cast<bool>(out);
  });
}

}  // namespace

std::string checkpointPath(const std::string& dir, int slot) {
  return dir + "/checkpoint-" + std::to_string(slot) + ".eqc";
}

QByteArray encodeCheckpoint(const RunCheckpoint& c) {
  const QByteArray payload = encodePayload(c);
  const QJsonObject header{
      {"format", kCheckpointFormat},
      {"version", kCheckpointVersion},
      {"byte_order", kByteOrder},
      {"sequence", static_cast<double>(c.sequence)},
      {"samples", c.samples},
      {"curve_points", c.curve_points},
      {"journal_bytes", static_cast<double>(c.journal_bytes)},
      {"journal_crc", hex32(c.journal_crc)},
      {"payload_bytes", static_cast<double>(payload.size())},
      {"payload_crc", hex32(crc32(payload.constData(), static_cast<std::size_t>(payload.size())))}};
  const QByteArray json = QJsonDocument(header).toJson(QJsonDocument::Compact);
  const QByteArray crc =
      hex32(crc32(json.constData(), static_cast<std::size_t>(json.size()))).toLatin1();
  return crc + ' ' + json + '\n' + payload;
}

RunCheckpoint decodeCheckpoint(const QByteArray& bytes, const std::string& what) {
  auto fail = [&](const std::string& why) -> RunCheckpoint {
    throw std::runtime_error(what + ": " + why);
  };
  const int newline = bytes.indexOf('\n');
  if (newline < 10 || bytes[8] != ' ') return fail("no header line (torn or not a checkpoint)");
  const QByteArray json = bytes.mid(9, newline - 9);
  std::uint32_t header_crc = 0;
  if (!parseHex32(QString::fromLatin1(bytes.left(8)), &header_crc) ||
      header_crc != crc32(json.constData(), static_cast<std::size_t>(json.size())))
    return fail("the header fails its checksum");
  const QJsonObject h = QJsonDocument::fromJson(json).object();
  if (h.value("format").toString() != kCheckpointFormat)
    return fail("not an Equilibria checkpoint");
  if (h.value("version").toInt() != kCheckpointVersion)
    return fail("checkpoint version " + std::to_string(h.value("version").toInt()) +
                ", this build reads version " + std::to_string(kCheckpointVersion));
  if (h.value("byte_order").toString() != kByteOrder)
    return fail("written on a " + h.value("byte_order").toString().toStdString() +
                "-endian machine");
  const qint64 payload_bytes = static_cast<qint64>(h.value("payload_bytes").toDouble(-1));
  const qint64 have = bytes.size() - newline - 1;
  if (payload_bytes != have)
    return fail("the state is " + std::to_string(have) + " bytes, the header says " +
                std::to_string(payload_bytes) + " (torn)");
  const char* payload = bytes.constData() + newline + 1;
  std::uint32_t payload_crc = 0;
  if (!parseHex32(h.value("payload_crc").toString(), &payload_crc) ||
      payload_crc != crc32(payload, static_cast<std::size_t>(have)))
    return fail("the state fails its checksum");
  RunCheckpoint c;
  c.sequence = static_cast<std::uint64_t>(h.value("sequence").toDouble());
  c.samples = h.value("samples").toInt();
  c.curve_points = h.value("curve_points").toInt();
  c.journal_bytes = static_cast<std::int64_t>(h.value("journal_bytes").toDouble());
  if (!parseHex32(h.value("journal_crc").toString(), &c.journal_crc))
    return fail("journal_crc is not 8 hex digits");
  if (c.sequence < 1 || c.samples < 1 || c.curve_points < 0 || c.journal_bytes < 1)
    return fail("sequence, samples, curve_points or journal_bytes out of range");
  In in(payload, static_cast<std::size_t>(have), what);
  decodePayload(in, &c);
  return c;
}

CheckpointWriter::CheckpointWriter(std::string dir, std::uint64_t next_sequence)
    : dir_(std::move(dir)), next_sequence_(next_sequence) {}

CheckpointWriter::~CheckpointWriter() {
  if (pending_.valid()) pending_.wait();
}

void CheckpointWriter::collect() {
  if (!pending_.valid()) return;
  try {
    bytes_ += pending_.get();
    ++written_;
  } catch (const std::exception& e) {
    if (warning_.empty()) warning_ = e.what();
  }
}

void CheckpointWriter::write(RunCheckpoint checkpoint) {
  const auto t0 = std::chrono::steady_clock::now();
  collect();  // the previous one is done before the next goes to the other slot
  checkpoint.sequence = next_sequence_++;
  const std::string path = checkpointPath(dir_, static_cast<int>(checkpoint.sequence % 2));
  pending_ = std::async(std::launch::async, [path, c = std::move(checkpoint)] {
    const QByteArray bytes = encodeCheckpoint(c);
    writeCheckpointFile(path, bytes);
    return static_cast<std::int64_t>(bytes.size());
  });
  write_s_ += secondsSince(t0);
}

void CheckpointWriter::wait() {
  const auto t0 = std::chrono::steady_clock::now();
  collect();
  write_s_ += secondsSince(t0);
}

std::string CheckpointWriter::takeWarning() {
  std::string w;
  w.swap(warning_);
  return w;
}

CheckpointChoice findCheckpoint(const std::string& dir, const std::string& journal_path,
                                const JournalContents& recorded) {
  CheckpointChoice choice;
  std::ifstream in(journal_path, std::ios::binary);
  const std::string journal((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::int64_t usable =
      std::min<std::int64_t>(recorded.valid_bytes, static_cast<std::int64_t>(journal.size()));
  std::vector<RunCheckpoint> candidates;
  for (int slot = 0; slot < 2; ++slot) {
    const std::string path = checkpointPath(dir, slot);
    QFile file(QString::fromStdString(path));
    if (!file.exists()) continue;
    const std::string name = QFileInfo(file).fileName().toStdString();
    if (!file.open(QIODevice::ReadOnly)) {
      choice.notes.push_back(name + ": cannot be read; not used");
      continue;
    }
    RunCheckpoint c;
    try {
      c = decodeCheckpoint(file.readAll(), name);
    } catch (const std::exception& e) {
      choice.notes.push_back(std::string(e.what()) + "; not used");
      continue;
    }
    std::string why;
    if (c.journal_bytes > usable)
      why = "taken after the end of the journal's valid records";
    else if (crc32(journal.data(), static_cast<std::size_t>(c.journal_bytes)) != c.journal_crc)
      why = "belongs to another journal";
    else if (c.samples > static_cast<int>(recorded.samples.size()) ||
             c.curve_points > static_cast<int>(recorded.curve.size()))
      why = "holds more samples or curve points than the journal";
    if (!why.empty()) {
      choice.notes.push_back(name + ": " + why + "; not used");
      continue;
    }
    candidates.push_back(std::move(c));
  }
  for (RunCheckpoint& c : candidates)
    if (!choice.checkpoint || c.sequence > choice.checkpoint->sequence) choice.checkpoint = c;
  return choice;
}

void removeCheckpoints(const std::string& dir) {
  QDir d(QString::fromStdString(dir));
  for (int slot = 0; slot < 2; ++slot) {
    const QString name = QString("checkpoint-%1.eqc").arg(slot);
    d.remove(name);
    for (const QString& temp :
         d.entryList(QStringList{"." + name + kTempFileMarker + "*"}, QDir::Files | QDir::Hidden))
      d.remove(temp);
  }
}

}  // namespace eq
