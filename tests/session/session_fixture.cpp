#include "session/session_fixture.hpp"

#include <fcntl.h>
#include <linux/fs.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>

#include "core/util/atomic_file.hpp"

namespace fs = std::filesystem;

namespace mdtest {

TempDir::TempDir() {
  std::string tmpl = (fs::temp_directory_path() / "md_test_XXXXXX").string();
  char* p = ::mkdtemp(tmpl.data());
  if (!p) throw std::runtime_error("mkdtemp failed");
  path = p;
}

TempDir::~TempDir() {
  std::error_code ec;
  for (auto& e : fs::recursive_directory_iterator(path, ec))
    fs::permissions(e.path(), fs::perms::owner_all, fs::perm_options::add, ec);
  fs::permissions(path, fs::perms::owner_all, fs::perm_options::add, ec);
  fs::remove_all(path, ec);
}

md::Rig smallRig(int width, int height) {
  md::Rig r;
  r.name = "test";
  for (int i = 0; i < 8; ++i) {
    md::Light l;
    l.id = i;
    const double ph = i * M_PI / 4;
    l.position_mm = {30 * std::cos(ph), 30 * std::sin(ph), 25};
    r.lights.push_back(l);
  }
  r.camera.width = width;
  r.camera.height = height;
  return r;
}

md::CapturePlan smallPlan(const md::Rig& rig) {
  md::CapturePlan p;
  p.default_exposures_us = {100, 1000};
  md::LightCondition on;
  on.id = "ALLON_000";
  on.kind = md::ConditionKind::AllOn;
  p.conditions.push_back(on);
  for (size_t i = 0; i < rig.lights.size(); ++i) {
    md::LightCondition c;
    c.id = md::pointConditionId(static_cast<int>(i));
    c.kind = md::ConditionKind::Point;
    c.led = static_cast<int>(i);
    c.time_s = static_cast<double>(i + 1);
    p.conditions.push_back(c);
  }
  return p;
}

md::Session makeSession(const fs::path& dir) {
  const md::Rig rig = smallRig();
  return md::Session::create(dir, rig, smallPlan(rig), md::Json{{"name", "test sample"}});
}

void editSessionJson(const fs::path& dir, const std::function<void(md::Json&)>& edit) {
  md::Json doc = md::readJsonFile(dir / "session.json");
  edit(doc);
  md::writeJsonFile(dir / "session.json", doc);
}

bool setImmutable(const std::filesystem::path& p, bool on) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return false;
  int flags = 0;
  bool ok = ::ioctl(fd, FS_IOC_GETFLAGS, &flags) == 0;
  if (ok) {
    flags = on ? (flags | FS_IMMUTABLE_FL) : (flags & ~FS_IMMUTABLE_FL);
    ok = ::ioctl(fd, FS_IOC_SETFLAGS, &flags) == 0;
  }
  ::close(fd);
  return ok;
}

}  // namespace mdtest
