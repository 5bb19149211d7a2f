#include "core/project/atomic_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace eq {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what, int error) {
  throw WriteError(path + ": " + what + " (" + std::strerror(error) + ")");
}

// temporary files of earlier, interrupted writes of the same file
void removeStaleTemporaries(const std::string& dir, const std::string& base) {
  DIR* d = opendir(dir.c_str());
  if (!d) return;
  const std::string prefix = "." + base + kTempFileMarker;
  std::vector<std::string> stale;
  while (const dirent* e = readdir(d))
    if (std::strncmp(e->d_name, prefix.c_str(), prefix.size()) == 0) stale.push_back(e->d_name);
  closedir(d);
  for (const std::string& name : stale) unlink((dir + "/" + name).c_str());
}

// the checks before a write: `path` splits into dir + base, and is new or a regular file
struct Target {
  std::string dir, base;
  mode_t mode{0644};
};

Target checkTarget(const std::string& path) {
  if (path.empty()) throw WriteError("(empty path): cannot be written");
  const size_t slash = path.rfind('/');
  Target t;
  t.dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  t.base = slash == std::string::npos ? path : path.substr(slash + 1);
  if (t.base.empty() || t.base == "." || t.base == "..")
    throw WriteError(path + ": cannot be written (not a file name)");
  struct stat st {};
  if (lstat(path.c_str(), &st) == 0) {
    if (S_ISLNK(st.st_mode)) {
      char target[512] = {};
      const ssize_t n = readlink(path.c_str(), target, sizeof target - 1);
      throw WriteError(path + ": is a symbolic link" +
                       (n > 0 ? " (to " + std::string(target, size_t(n)) + ")" : std::string()) +
                       "; not replaced and not followed (remove it or write elsewhere)");
    }
    if (!S_ISREG(st.st_mode))
      throw WriteError(path + ": exists and is not a regular file; not replaced");
    t.mode = st.st_mode & 07777;
  } else if (errno != ENOENT) {
    fail(path, "cannot be written", errno);
  }
  removeStaleTemporaries(t.dir, t.base);
  return t;
}

// an empty temporary file next to the target; returns its descriptor
int createTemporary(const std::string& path, const Target& t, std::string& temp) {
  temp = t.dir + "/." + t.base + kTempFileMarker + "XXXXXX";
  const int fd = mkstemp(temp.data());
  if (fd < 0) fail(path, "cannot create a temporary file in " + t.dir, errno);
  return fd;
}

// fsync + close `fd` (the temporary file), rename it over `path`, sync the directory
void commit(const std::string& path, const Target& t, int fd, const std::string& temp) {
  auto abandon = [&](const std::string& what, int error) {
    if (fd >= 0) close(fd);
    unlink(temp.c_str());
    fail(path, what, error);
  };
  if (fchmod(fd, t.mode) != 0) abandon("cannot set permissions", errno);
  if (fsync(fd) != 0) abandon("cannot be written to disk (fsync)", errno);
  const int closed = close(fd);
  fd = -1;
  if (closed != 0) abandon("cannot be written (close)", errno);
  if (rename(temp.c_str(), path.c_str()) != 0) abandon("cannot be put in place (rename)", errno);
  // the rename itself is durable only once the directory is synced; not every file system
  // supports that, and the data is already in place, so this one is best effort
  const int dfd = open(t.dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    fsync(dfd);
    close(dfd);
  }
}

}  // namespace

void writeFileAtomically(const std::string& path, const QByteArray& bytes) {
  const Target t = checkTarget(path);
  std::string temp;
  const int fd = createTemporary(path, t, temp);
  const char* data = bytes.constData();
  size_t left = static_cast<size_t>(bytes.size());
  while (left > 0) {
    const ssize_t n = write(fd, data, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : EIO;
      close(fd);
      unlink(temp.c_str());
      fail(path, "cannot be written", error);
    }
    data += n;
    left -= static_cast<size_t>(n);
  }
  commit(path, t, fd, temp);
}

void writeFileAtomically(const std::string& path,
                         const std::function<bool(const std::string& temp_path)>& produce) {
  const Target t = checkTarget(path);
  std::string temp;
  close(createTemporary(path, t, temp));
  bool ok = false;
  try {
    ok = produce(temp);
  } catch (...) {
    unlink(temp.c_str());
    throw;
  }
  // the producer wrote by name: reopen what it wrote, to sync and check it
  const int fd = ok ? open(temp.c_str(), O_RDWR) : -1;
  if (fd < 0) {
    const int error = ok ? errno : EIO;
    unlink(temp.c_str());
    fail(path, "cannot be written", error);
  }
  commit(path, t, fd, temp);
}

}  // namespace eq
