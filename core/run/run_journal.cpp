#include "core/run/run_journal.h"

#include <QJsonArray>
#include <QJsonDocument>
#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <sys/stat.h>
#include <unistd.h>

namespace eq {
namespace {

// ---- exact numbers: hexadecimal floating point (std::to_chars / from_chars, no locale) ----

std::string hexDouble(double v) {
  std::array<char, 64> buffer{};
  const auto result =
      std::to_chars(buffer.data(), buffer.data() + buffer.size(), v, std::chars_format::hex);
  return std::string(buffer.data(), result.ptr);
}

double parseHexDouble(const std::string& text, const std::string& what) {
  double v = 0.0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, v, std::chars_format::hex);
  if (result.ec != std::errc() || result.ptr != end)
    throw std::runtime_error(what + ": '" + text + "' is not a hexadecimal number");
  return v;
}

QString hexVector(const Eigen::VectorXd& v) {
  std::string out;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i > 0) out += ' ';
    out += hexDouble(v[i]);
  }
  return QString::fromStdString(out);
}

Eigen::VectorXd parseHexVector(const QJsonValue& value, const std::string& what) {
  const std::string text = value.toString().toStdString();
  std::vector<double> numbers;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    numbers.push_back(parseHexDouble(text.substr(start, end - start), what));
    start = end + 1;
  }
  return Eigen::Map<const Eigen::VectorXd>(numbers.data(),
                                           static_cast<Eigen::Index>(numbers.size()));
}

QJsonObject summaryRecord(const ReachSummary& s) {
  return {{"count", s.count},
          {"failed", s.failed},
          {"zero_component_count", s.zero_component_count},
          {"mean_error_mm", QString::fromStdString(hexDouble(s.mean_error_mm))},
          {"sd_error_mm", QString::fromStdString(hexDouble(s.sd_error_mm))},
          {"max_error_mm", QString::fromStdString(hexDouble(s.max_error_mm))},
          {"median_error_mm", QString::fromStdString(hexDouble(s.median_error_mm))},
          {"mean_stimulation", QString::fromStdString(hexDouble(s.mean_stimulation))},
          {"zero_threshold", QString::fromStdString(hexDouble(s.zero_threshold))}};
}

ReachSummary parseSummary(const QJsonObject& o, const std::string& what) {
  ReachSummary s;
  s.count = o.value("count").toInt();
  s.failed = o.value("failed").toInt();
  s.zero_component_count = o.value("zero_component_count").toInt();
  auto number = [&](const char* key) {
    return parseHexDouble(o.value(key).toString().toStdString(), what + "." + key);
  };
  s.mean_error_mm = number("mean_error_mm");
  s.sd_error_mm = number("sd_error_mm");
  s.max_error_mm = number("max_error_mm");
  s.median_error_mm = number("median_error_mm");
  s.mean_stimulation = number("mean_stimulation");
  s.zero_threshold = number("zero_threshold");
  return s;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void flattenInto(const QJsonValue& v, const QString& prefix, QJsonObject* out) {
  if (v.isObject()) {
    const QJsonObject o = v.toObject();
    for (auto it = o.begin(); it != o.end(); ++it)
      flattenInto(it.value(), prefix.isEmpty() ? it.key() : prefix + "." + it.key(), out);
  } else {
    out->insert(prefix, v);
  }
}

QString valueText(const QJsonValue& v) {
  if (v.isUndefined()) return "absent";
  if (v.isString()) return "\"" + v.toString() + "\"";
  const auto compact = QJsonDocument::Compact;
  if (v.isArray()) return QString::fromUtf8(QJsonDocument(v.toArray()).toJson(compact));
  if (v.isObject()) return QString::fromUtf8(QJsonDocument(v.toObject()).toJson(compact));
  return QJsonDocument(QJsonArray{v}).toJson(QJsonDocument::Compact).mid(1).chopped(1);
}

[[noreturn]] void ioError(const std::string& path, const char* what) {
  throw std::runtime_error(path + ": " + what + ": " + std::strerror(errno));
}

}  // namespace

std::uint32_t crc32(const char* data, std::size_t size, std::uint32_t previous) {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t crc = previous ^ 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i)
    crc = table[(crc ^ static_cast<unsigned char>(data[i])) & 0xFFu] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

QJsonObject journalSettings(const Project& project) {
  QJsonObject o = projectToJson(project);
  o.remove("state");
  o.remove("history");
  return o;
}

std::vector<std::string> settingsDifferences(const QJsonObject& journal, const QJsonObject& now) {
  QJsonObject a, b;
  flattenInto(journal, "", &a);
  flattenInto(now, "", &b);
  std::vector<std::string> out;
  QStringList keys = a.keys();
  for (const QString& k : b.keys())
    if (!a.contains(k)) keys.append(k);
  for (const QString& k : keys) {
    if (a.value(k) == b.value(k)) continue;
    out.push_back(
        (k + ": " + valueText(a.value(k)) + " in the journal, " + valueText(b.value(k)) + " now")
            .toStdString());
  }
  return out;
}

JournalContents readJournal(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  JournalContents j;
  std::size_t offset = 0;
  bool have_header = false;
  while (offset < bytes.size()) {
    const std::size_t newline = bytes.find('\n', offset);
    // a record is "<8 hex digits of CRC-32> <compact JSON>\n"; anything else ends the journal
    bool valid = newline != std::string::npos && newline - offset > 9 && bytes[offset + 8] == ' ';
    QJsonObject record;
    if (valid) {
      const std::string crc_text = bytes.substr(offset, 8);
      const char* payload = bytes.data() + offset + 9;
      const std::size_t payload_size = newline - offset - 9;
      std::uint32_t crc = 0;
      const auto parsed = std::from_chars(crc_text.data(), crc_text.data() + 8, crc, 16);
      valid = parsed.ec == std::errc() && parsed.ptr == crc_text.data() + 8 &&
              crc == crc32(payload, payload_size);
      if (valid) {
        QJsonParseError error{};
        const QJsonDocument doc =
            QJsonDocument::fromJson(QByteArray(payload, static_cast<int>(payload_size)), &error);
        valid = error.error == QJsonParseError::NoError && doc.isObject();
        record = doc.object();
      }
    }
    if (!valid) {
      // a whole first line that is no header: another file, never overwrite it
      if (!have_header && newline != std::string::npos)
        throw std::runtime_error(path + ": not an Equilibria journal (no valid header record)");
      // only the last record can be torn (the file is append-only, each append synced)
      const std::size_t rest = bytes.find('\n', offset);
      if (rest != std::string::npos && rest + 1 < bytes.size())
        throw std::runtime_error(path + ": damaged record at byte " + std::to_string(offset) +
                                 " before the end of the journal");
      j.dropped_bytes = static_cast<std::int64_t>(bytes.size() - offset);
      break;
    }
    const std::string where = path + " at byte " + std::to_string(offset);
    const QString type = record.value("type").toString();
    if (!have_header) {
      if (type != "header" || record.value("format").toString() != kJournalFormat)
        throw std::runtime_error(where + ": not an Equilibria journal");
      if (record.value("version").toInt() != kJournalVersion)
        throw std::runtime_error(where + ": journal version " +
                                 std::to_string(record.value("version").toInt()) +
                                 ", this build reads version " + std::to_string(kJournalVersion));
      j.settings = record.value("settings").toObject();
      j.method = record.value("method").toString().toStdString();
      j.base = record.value("base").toObject();
      have_header = true;
    } else if (type == "sample") {
      const int index = record.value("index").toInt(-1);
      if (index != static_cast<int>(j.samples.size()))
        throw std::runtime_error(where + ": sample " + std::to_string(index) + ", expected " +
                                 std::to_string(j.samples.size()));
      Sample s;
      s.u = parseHexVector(record.value("u"), where + " u");
      s.u_policy = parseHexVector(record.value("u_policy"), where + " u_policy");
      s.x = parseHexVector(record.value("x"), where + " x");
      s.x_ref = parseHexVector(record.value("x_ref"), where + " x_ref");
      s.usable = record.value("usable").toBool();
      s.noisy = record.value("noisy").toBool();
      s.settle_time_s =
          parseHexDouble(record.value("settle_time_s").toString().toStdString(), where);
      s.failure = record.value("failure").toString().toStdString();
      j.samples.push_back(std::move(s));
    } else if (type == "grid") {
      j.curve.emplace_back(record.value("samples").toInt(),
                           parseSummary(record.value("summary").toObject(), where));
    } else if (type == "edit") {
      j.edits.push_back(
          {record.value("samples").toInt(), record.value("key").toString(), record.value("value")});
    } else if (type == "end") {
      j.finished = true;
    } else {
      throw std::runtime_error(where + ": unknown record type '" + type.toStdString() + "'");
    }
    offset = newline + 1;
    j.valid_bytes = static_cast<std::int64_t>(offset);
  }
  j.has_header = have_header;
  return j;
}

JournalWriter::JournalWriter(const std::string& path, const QJsonObject& settings,
                             const std::string& method, const QJsonObject& base)
    : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) ioError(path, "cannot create the journal");
  QJsonObject header{{"type", "header"},
                     {"format", kJournalFormat},
                     {"version", kJournalVersion},
                     {"method", QString::fromStdString(method)},
                     {"settings", settings}};
  if (!base.isEmpty()) header.insert("base", base);
  appendRecord(header);
  // the new file's directory entry must survive a power cut too
  const std::string dir =
      path.find('/') == std::string::npos ? "." : path.substr(0, path.rfind('/'));
  const int dir_fd = ::open(dir.empty() ? "/" : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
  // the header synchronously (no sync thread yet: a failure here throws cleanly)
  if (::fdatasync(fd_) != 0) ioError(path, "cannot sync the journal");
  synced_seq_ = written_seq_;
  startSyncThread();
}

JournalWriter::JournalWriter(const std::string& path, std::int64_t valid_bytes) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd_ < 0) ioError(path, "cannot open the journal");
  if (::ftruncate(fd_, valid_bytes) != 0) ioError(path, "cannot cut the torn record");
  {  // the CRC of what stays, to bind checkpoints to this journal
    std::ifstream in(path, std::ios::binary);
    std::vector<char> chunk(1 << 16);
    std::int64_t left = valid_bytes;
    while (left > 0 && in) {
      const std::int64_t want =
          std::min<std::int64_t>(left, static_cast<std::int64_t>(chunk.size()));
      in.read(chunk.data(), static_cast<std::streamsize>(want));
      const std::streamsize got = in.gcount();
      if (got <= 0) break;
      file_crc_ = crc32(chunk.data(), static_cast<std::size_t>(got), file_crc_);
      left -= got;
    }
    if (left != 0) {
      errno = EIO;
      ioError(path, "cannot read the journal back");
    }
    file_size_ = valid_bytes;
  }
  if (::lseek(fd_, 0, SEEK_END) < 0) ioError(path, "cannot seek");
  if (::fdatasync(fd_) != 0) ioError(path, "cannot sync");
  startSyncThread();
}

JournalWriter::~JournalWriter() {
  {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return synced_seq_ >= written_seq_ || sync_errno_ != 0; });
    stop_ = true;
  }
  changed_.notify_all();
  if (sync_thread_.joinable()) sync_thread_.join();
  if (fd_ >= 0) ::close(fd_);
}

void JournalWriter::startSyncThread() {
  sync_thread_ = std::thread([this] { syncLoop(); });
}

void JournalWriter::syncLoop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [this] { return stop_ || written_seq_ > synced_seq_; });
    if (written_seq_ == synced_seq_ && stop_) return;
    const std::int64_t target = written_seq_;
    lock.unlock();
    const int result = ::fdatasync(fd_);
    const int error = result == 0 ? 0 : errno;
    lock.lock();
    if (error != 0) sync_errno_ = error;
    synced_seq_ = target;
    changed_.notify_all();
  }
}

void JournalWriter::waitDurable() {
  const auto t0 = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return synced_seq_ >= written_seq_ || sync_errno_ != 0; });
  write_s_ += secondsSince(t0);
  if (sync_errno_ != 0) {
    errno = sync_errno_;
    ioError(path_, "cannot sync the journal");
  }
}

void JournalWriter::appendRecord(const QJsonObject& record) {
  const auto t0 = std::chrono::steady_clock::now();
  const QByteArray payload = QJsonDocument(record).toJson(QJsonDocument::Compact);
  char crc_text[10];
  std::snprintf(
      crc_text, sizeof crc_text, "%08x ",
      static_cast<unsigned>(crc32(payload.constData(), static_cast<std::size_t>(payload.size()))));
  // one write() per record, so a kill leaves at most the last record torn
  const QByteArray line = QByteArray(crc_text, 9) + payload + '\n';
  const char* data = line.constData();
  std::size_t left = static_cast<std::size_t>(line.size());
  while (left > 0) {
    const ssize_t n = ::write(fd_, data, left);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) ioError(path_, "cannot write the journal");
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  bytes_ += line.size();
  file_size_ += line.size();
  file_crc_ = crc32(line.constData(), static_cast<std::size_t>(line.size()), file_crc_);
  write_s_ += secondsSince(t0);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++written_seq_;
  }
  changed_.notify_all();  // the sync thread makes it durable while the caller goes on
}

void JournalWriter::appendSample(int index, const Sample& s) {
  QJsonObject o{{"type", "sample"},
                {"index", index},
                {"u", hexVector(s.u)},
                {"u_policy", hexVector(s.u_policy)},
                {"x", hexVector(s.x)},
                {"x_ref", hexVector(s.x_ref)},
                {"usable", s.usable},
                {"noisy", s.noisy},
                {"settle_time_s", QString::fromStdString(hexDouble(s.settle_time_s))}};
  if (!s.failure.empty()) o.insert("failure", QString::fromStdString(s.failure));
  appendRecord(o);
}

void JournalWriter::appendCurvePoint(int samples, const ReachSummary& summary) {
  appendRecord({{"type", "grid"}, {"samples", samples}, {"summary", summaryRecord(summary)}});
}

void JournalWriter::appendEdit(int samples, const QString& key, const QJsonValue& value) {
  appendRecord({{"type", "edit"}, {"samples", samples}, {"key", key}, {"value", value}});
}

void JournalWriter::appendEnd() {
  appendRecord({{"type", "end"}});
  waitDurable();
}

}  // namespace eq
