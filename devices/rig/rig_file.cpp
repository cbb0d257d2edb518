#include "devices/rig/rig_file.hpp"

#include <QCoreApplication>
#include <cstdlib>
#include <mutex>
#include <set>

#include "core/util/error.hpp"

namespace md::dev {

RigFile RigFile::load(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) throw md::IoError(path.string(), "", "rig file not found");
  return parse(md::readJsonFile(path), path.string());
}

RigFile RigFile::parse(const Json& doc, const std::string& file) {
  const JsonRef root(doc, file);
  root.requireObject();
  if (root.has("format") && root["format"].str() != "microdome-rig")
    root["format"].fail("expected \"microdome-rig\"");
  if (root.has("version") && root["version"].integer() != 1) root["version"].fail("unsupported version (this build reads 1)");
  RigFile r;
  r.file = file;
  r.name = root.strOr("name", "unnamed");
  r.description = root.strOr("description", "");
  r.calibration = root.strOr("calibration", "");
  const JsonRef devs = root["devices"];
  devs.requireArray();
  std::set<std::string> names;
  std::set<int> kinds;
  for (size_t i = 0; i < devs.size(); ++i) {
    const JsonRef d = devs[i];
    d.requireObject();
    DeviceSpec s;
    s.file = file;
    s.pointer = d.pointer();
    s.name = d["name"].str();
    if (s.name.empty()) d["name"].fail("must not be empty");
    if (!names.insert(s.name).second) d["name"].fail("another device is already called '" + s.name + "'");
    const auto kind = parseDeviceKind(QString::fromStdString(d["kind"].str()));
    if (!kind) d["kind"].fail("must be \"camera\", \"dome\" or \"stage\"");
    s.kind = *kind;
    if (!kinds.insert(static_cast<int>(s.kind)).second)
      d["kind"].fail(std::string("a rig has one ") + deviceKindName(s.kind) + "; this is the second");
    s.driver = d["driver"].str();
    if (d.has("settings")) {
      d["settings"].requireObject();
      s.settings = d["settings"].raw();
    }
    r.devices.push_back(std::move(s));
  }
  return r;
}

const DeviceSpec* RigFile::find(DeviceKind kind) const {
  for (const auto& d : devices)
    if (d.kind == kind) return &d;
  return nullptr;
}

std::filesystem::path RigFile::calibrationDir() const {
  if (calibration.empty()) return {};
  const std::filesystem::path p(calibration);
  if (p.is_absolute() || file.empty()) return p;
  return std::filesystem::path(file).parent_path() / p;
}

Json RigFile::toJson() const {
  Json j;
  j["format"] = "microdome-rig";
  j["version"] = 1;
  j["name"] = name;
  j["description"] = description;
  if (!calibration.empty()) j["calibration"] = calibration;
  j["devices"] = Json::array();
  for (const auto& d : devices)
    j["devices"].push_back({{"name", d.name}, {"kind", deviceKindName(d.kind)}, {"driver", d.driver}, {"settings", d.settings}});
  return j;
}

std::vector<Device*> RigDevices::all() const {
  std::vector<Device*> v;
  if (camera) v.push_back(camera.get());
  if (dome) v.push_back(dome.get());
  if (stage) v.push_back(stage.get());
  return v;
}

void registerBuiltinDrivers() {
  static std::once_flag once;
  std::call_once(once, [] {
    auto& r = DriverRegistry::instance();
    registerCameraDrivers(r);
    registerStageDrivers(r);
    registerSimDrivers(r);
#if MICRODOME_HAVE_DOME_DRIVER
    registerDomeDrivers(r);
#endif
  });
}

RigDevices createRig(const RigFile& rig) {
  registerBuiltinDrivers();
  RigDevices out;
  // The camera first: a simulated camera's scene settings configure the simulated world the dome
  // and stage share.
  for (DeviceKind k : {DeviceKind::Camera, DeviceKind::LightDome, DeviceKind::Stage}) {
    const DeviceSpec* s = rig.find(k);
    if (!s) continue;
    std::unique_ptr<Device> d = DriverRegistry::instance().create(*s);
    switch (k) {
      case DeviceKind::Camera: out.camera.reset(qobject_cast<Camera*>(d.release())); break;
      case DeviceKind::LightDome: out.dome.reset(qobject_cast<LightDome*>(d.release())); break;
      case DeviceKind::Stage: out.stage.reset(qobject_cast<Stage*>(d.release())); break;
    }
  }
  return out;
}

std::filesystem::path rigsDirectory() {
  std::vector<std::filesystem::path> candidates;
  if (QCoreApplication::instance())
    candidates.push_back(std::filesystem::path(QCoreApplication::applicationDirPath().toStdString()) / ".." / "share" / "microdome" / "rigs");
  candidates.push_back("/usr/share/microdome/rigs");
  candidates.push_back("/usr/local/share/microdome/rigs");
  candidates.push_back(MICRODOME_RIGS_SOURCE_DIR);
  for (const auto& c : candidates)
    if (std::filesystem::exists(c / "simulated.json")) return c;
  return MICRODOME_RIGS_SOURCE_DIR;
}

std::filesystem::path defaultRigPath() {
  if (const char* e = std::getenv("MICRODOME_RIG"); e && *e) return e;
  return rigsDirectory() / "simulated.json";
}

}  // namespace md::dev
