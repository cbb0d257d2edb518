// SessionLock: an advisory flock(2) on SESSION/.lock naming its holder (docs/session-format.md).
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

#include "core/session/result_commit.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

namespace md {
namespace {

std::string hostName() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown host";
  return buf;
}

std::string readAll(int fd) {
  std::string out;
  char buf[512];
  off_t off = 0;
  for (;;) {
    const ssize_t n = ::pread(fd, buf, sizeof buf, off);
    if (n <= 0) break;
    out.append(buf, size_t(n));
    off += n;
    if (out.size() > 4096) break;
  }
  return out;
}

// "`fit` (pid 1234 on host, since …)" from the holder's JSON line, or a plain phrase without one
// (the holder took the lock an instant ago and has not written its name yet).
std::string describeHolder(const std::string& text) {
  try {
    const Json j = Json::parse(text);
    std::string d = "`" + j.value("step", std::string("?")) + "` (pid " + std::to_string(j.value("pid", 0));
    const std::string host = j.value("host", std::string());
    if (!host.empty()) d += " on " + host;
    const std::string since = j.value("since_utc", std::string());
    if (!since.empty()) d += ", since " + since;
    return d + ")";
  } catch (const std::exception&) {
    return "another process";
  }
}

}  // namespace

SessionLock::SessionLock(SessionLock&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}

SessionLock& SessionLock::operator=(SessionLock&& o) noexcept {
  if (this != &o) {
    release();
    fd_ = std::exchange(o.fd_, -1);
  }
  return *this;
}

SessionLock::~SessionLock() { release(); }

void SessionLock::release() {
  if (fd_ < 0) return;
  // Clear the holder before unlocking; the file itself stays (removing it would race a new holder).
  if (::ftruncate(fd_, 0) != 0) { /* the lock is released below either way */ }
  ::flock(fd_, LOCK_UN);
  ::close(fd_);
  fd_ = -1;
}

SessionLock SessionLock::acquire(const std::filesystem::path& dir, const std::string& step) {
  const std::filesystem::path file = dir / ".lock";
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    throw IoError(file.string(), {}, std::string("cannot open the session lock: ") + std::strerror(errno));
  int rc;
  do rc = ::flock(fd, LOCK_EX | LOCK_NB);
  while (rc != 0 && errno == EINTR);
  if (rc != 0) {
    const int err = errno;
    const std::string holder = err == EWOULDBLOCK ? readAll(fd) : std::string();
    ::close(fd);
    if (err == EWOULDBLOCK)
      throw IoError(dir.string(), {},
                    "session is being written by " + describeHolder(holder) +
                        "; wait for it to finish (the lock is " + file.string() + ")");
    throw IoError(file.string(), {}, std::string("cannot lock the session: ") + std::strerror(err));
  }
  SessionLock lock;
  lock.fd_ = fd;
  const Json holder{{"pid", long(::getpid())}, {"step", step}, {"host", hostName()}, {"since_utc", utcNowIso()}};
  const std::string line = holder.dump() + "\n";
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, line.data(), line.size(), 0) != ssize_t(line.size()))
    throw IoError(file.string(), {}, std::string("cannot write the session lock: ") + std::strerror(errno));
  return lock;
}

SessionLock Session::lockForWriting(const std::string& step) const {
  requireWritable("run `" + step + "`");
  SessionLock lock = SessionLock::acquire(dir_, step);
  // The previous writer may have stopped part way through committing its results.
  recoverResultCommits(*this);
  return lock;
}

}  // namespace md
