#include "core/util/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <random>

#include "core/util/error.hpp"

namespace md {
namespace fs = std::filesystem;

namespace {
std::mutex g_hookMutex;
DiskSpaceHook g_hook;

std::string osReason(int err) { return std::strerror(err); }

[[noreturn]] void throwIo(const fs::path& p, const std::string& what, int err) {
  throw IoError(p.string(), {}, what + ": " + osReason(err));
}

// Why a file could not be made in its folder, naming the folder that refuses and the real reason:
// a missing folder is traced up to the nearest one that exists (a step that could not make its
// sub-folder in an immutable or read-only folder fails on the file inside it).
std::string createFailure(const fs::path& path, int err) {
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  auto refusal = [](int e) {
    switch (e) {
      case EPERM: return std::string("Operation not permitted (the folder is immutable, or the file system refuses it)");
      case EACCES: return std::string("Permission denied");
      case EROFS: return std::string("the file system is mounted read-only");
      default: return osReason(e);
    }
  };
  std::error_code ec;
  if (err == ENOENT && !fs::exists(parent, ec)) {
    fs::path missing = parent, existing = parent.parent_path();
    while (!existing.empty() && !fs::exists(existing, ec)) {
      missing = existing;
      existing = existing.parent_path();
    }
    std::string why = "cannot create: the folder " + missing.string() + " does not exist";
    if (!existing.empty() && ::access(existing.c_str(), W_OK) != 0)
      why += ", and " + existing.string() + " refuses new entries: " + refusal(errno);
    return why;
  }
  if (err == EPERM || err == EACCES || err == EROFS) return "cannot create a file in " + parent.string() + ": " + refusal(err);
  return "cannot create: " + osReason(err);
}

fs::path tempPathFor(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  std::random_device rd;
  return path.parent_path() /
         ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
          std::to_string(counter++) + "-" + std::to_string(rd() % 100000));
}

void checkSpace(const fs::path& path, size_t needed) {
  DiskSpaceHook hook;
  {
    std::lock_guard lock(g_hookMutex);
    hook = g_hook;
  }
  if (hook && static_cast<long long>(needed) > hook(path)) throwIo(path, "cannot write", ENOSPC);
}

void fsyncPath(const fs::path& p, bool directory) {
  const int fd = ::open(p.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) return;  // best effort for directories on odd file systems
  ::fsync(fd);
  ::close(fd);
}

// Writes all of `bytes` to fd, retrying on EINTR and short writes. Returns 0 or the errno.
int writeFully(int fd, std::string_view bytes) {
  const char* p = bytes.data();
  size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  return 0;
}

void writeAll(int fd, const fs::path& tmp, const fs::path& target, std::string_view bytes) {
  if (const int err = writeFully(fd, bytes)) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throwIo(target, "cannot write", err);
  }
}
}  // namespace

void setDiskSpaceHookForTesting(DiskSpaceHook hook) {
  std::lock_guard lock(g_hookMutex);
  g_hook = std::move(hook);
}

void writeFileAtomic(const fs::path& path, std::string_view bytes) {
  checkSpace(path, bytes.size());
  const fs::path tmp = tempPathFor(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    throw IoError(path.string(), {}, createFailure(path, err));
  }
  writeAll(fd, tmp, path, bytes);
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    throwIo(path, "cannot sync", err);
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throwIo(path, "cannot rename into place", err);
  }
  fsyncPath(path.parent_path().empty() ? fs::path(".") : path.parent_path(), true);
}

void writeFileAtomicWith(const fs::path& path, const std::function<void(const fs::path& tmp)>& writer) {
  const fs::path tmp = tempPathFor(path);
  try {
    // Probe that the folder is writable before running a possibly long writer.
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
      const int err = errno;
      throw IoError(path.string(), {}, createFailure(path, err));
    }
    ::close(fd);
    writer(tmp);
    std::error_code ec;
    const auto size = fs::file_size(tmp, ec);
    if (ec) throw IoError(path.string(), {}, "writer produced no file");
    checkSpace(path, static_cast<size_t>(size));
    fsyncPath(tmp, false);
    if (::rename(tmp.c_str(), path.c_str()) != 0) throwIo(path, "cannot rename into place", errno);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  fsyncPath(path.parent_path().empty() ? fs::path(".") : path.parent_path(), true);
}

bool isAtomicWriteTemporary(const fs::path& path) {
  const std::string n = path.filename().string();
  return n.rfind('.', 0) == 0 && n.find(".tmp-") != std::string::npos;
}

void appendLineDurable(const fs::path& path, std::string_view line) {
  checkSpace(path, line.size() + 1);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throwIo(path, "cannot open for append", errno);
  std::string buf(line);
  buf.push_back('\n');
  struct stat st {};
  const off_t before = ::fstat(fd, &st) == 0 ? st.st_size : -1;
  if (const int err = writeFully(fd, buf)) {
    // A short write (a full disk) would leave a torn line before the next one: cut it off again.
    if (before >= 0 && ::ftruncate(fd, before) == 0) ::fsync(fd);
    ::close(fd);
    throwIo(path, "cannot append", err);
  }
  ::fsync(fd);
  ::close(fd);
}

std::string readFile(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throwIo(path, "cannot open", errno);
  std::string out;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throwIo(path, "cannot read", err);
    }
    if (n == 0) break;
    out.append(buf, static_cast<size_t>(n));
  }
  ::close(fd);
  return out;
}

}  // namespace md
