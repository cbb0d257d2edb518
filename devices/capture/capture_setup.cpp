#include "devices/capture/capture_setup.hpp"

#include "core/calibration/calibration_file.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/capture/standard_plan.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"
#include "devices/api/sync.hpp"
#include "devices/sim/sim_camera.hpp"
#include "devices/sim/sim_world.hpp"

namespace md::capture {

namespace fs = std::filesystem;

dev::SimWorld* simulatedWorld(const dev::RigDevices& devices) {
  if (auto* c = dynamic_cast<dev::SimCamera*>(devices.camera.get())) return &c->world();
  return nullptr;
}

void closeRig(dev::RigDevices& devices) {
  for (dev::Device* d : devices.all()) {
    if (!d || !d->isOpen()) continue;
    try {
      if (auto* dome = dynamic_cast<dev::LightDome*>(d)) dev::allOffSync(*dome, 2000);
    } catch (const std::exception&) {
    }
    try {
      dev::closeSync(*d, 2000);
    } catch (const std::exception&) {
    }
  }
}

bool captureIncomplete(const Session& s) {
  const auto done = s.journal().hdrDone();
  for (const auto& c : s.plan().conditions)
    if (!done.count(c.id)) return true;
  return false;
}

namespace {

dev::RigDevices openRig(const dev::RigFile& rig, double time_scale, dev::SimWorld** sim) {
  if (!rig.find(dev::DeviceKind::Camera))
    throw InputError(rig.file.empty() ? "rig" : rig.file, "/devices", "the rig has no camera; a capture needs a camera and a dome");
  if (!rig.find(dev::DeviceKind::LightDome))
    throw InputError(rig.file.empty() ? "rig" : rig.file, "/devices", "the rig has no dome; a capture needs a camera and a dome");
  dev::RigDevices d = dev::createRig(rig);  // unknown drivers and bad settings are named here
  *sim = simulatedWorld(d);
  if (*sim) (*sim)->setTimeScale(time_scale);
  try {
    for (dev::Device* x : d.all())
      if (x) dev::openSync(*x, 15000);
  } catch (...) {
    closeRig(d);
    throw;
  }
  return d;
}

// The science's view of the rig: the simulated scene's rig, or the default dome layout with the
// camera's size, bit depth and the rig file's pixel pitch.
Rig scienceRig(const dev::RigFile& file, const dev::RigDevices& d, dev::SimWorld* sim) {
  if (sim) {
    Rig r = sim->scene().rig();
    r.name = file.name.empty() ? "simulated" : file.name;
    return r;
  }
  Rig r;
  r.name = file.name.empty() ? "rig" : file.name;
  r.lights = defaultDomeLayout();
  if (int(r.lights.size()) != d.dome->ledCount())
    throw InputError(file.file, "/devices", "the dome reports " + std::to_string(d.dome->ledCount()) +
                                                " LEDs but the dome layout has " + std::to_string(r.lights.size()));
  r.camera.width = int(d.camera->propertyValue(dev::Camera::kWidth, 0).toLongLong());
  r.camera.height = int(d.camera->propertyValue(dev::Camera::kHeight, 0).toLongLong());
  if (r.camera.width <= 0 || r.camera.height <= 0) throw InputError(file.file, "camera", "the camera reports no image size");
  const auto fmt = d.camera->pixelFormat();
  r.camera.bit_depth = fmt ? dev::pixelFormatBits(*fmt) : 8;
  const dev::DeviceSpec* cs = file.find(dev::DeviceKind::Camera);
  r.camera.pixel_pitch_um = cs->settingsRef().numOr("pixel_pitch_um", r.camera.pixel_pitch_um);
  return r;
}

Json sensorJson(const dev::RigDevices& d, dev::SimWorld* sim, const Rig& rig) {
  Json j = sim ? sim->scene().sensorJson() : Json::object();
  j["bit_depth"] = rig.camera.bit_depth;
  if (!sim) {
    j["black_level_dn"] = d.camera->propertyValue("black_level_dn", 0.0).toDouble();
    j["gain_e_per_dn"] = 1.0;
    j["read_noise_dn"] = 2.0;
  }
  j["driver"] = d.camera->driver().toStdString();
  j["description"] = d.camera->description().toStdString();
  if (auto f = d.camera->pixelFormat()) j["pixel_format"] = dev::pixelFormatName(*f);
  return j;
}

void checkExposures(const CapturePlan& plan, const dev::Camera& cam, const std::string& where) {
  const auto p = cam.findProperty(dev::Camera::kExposure);
  if (!p) return;
  const double lo = p->minimum.isValid() ? p->minimum.toDouble() : 0.0;
  const double hi = p->maximum.isValid() ? p->maximum.toDouble() : INFINITY;
  auto check = [&](double e, const std::string& field) {
    if (e < lo || e > hi)
      throw InputError(where, field, "exposure " + std::to_string(e) + " us is outside the camera's limits (" +
                                         std::to_string(lo) + " .. " + std::to_string(hi) + " us)");
  };
  for (size_t k = 0; k < plan.default_exposures_us.size(); ++k)
    check(plan.default_exposures_us[k], "/default_exposures_us/" + std::to_string(k));
  for (size_t i = 0; i < plan.conditions.size(); ++i)
    for (size_t k = 0; k < plan.conditions[i].exposures_us.size(); ++k)
      check(plan.conditions[i].exposures_us[k], "/conditions/" + std::to_string(i) + "/exposures_us/" + std::to_string(k));
}

CapturePlan loadPlan(const std::string& plan, const Rig& rig, const dev::LightDome& dome) {
  CapturePlan p;
  if (plan == "standard") {
    p = standardCapturePlan(rig);
  } else {
    const Json doc = readJsonFile(plan);
    p = CapturePlan::fromJson(JsonRef(doc, plan), rig.lights.size());
  }
  for (size_t i = 0; i < p.conditions.size(); ++i) {
    const auto& c = p.conditions[i];
    if (c.kind == ConditionKind::Point && c.led >= dome.ledCount())
      throw InputError(plan, "/conditions/" + std::to_string(i) + "/led",
                       "LED " + std::to_string(c.led) + " does not exist: the dome has " + std::to_string(dome.ledCount()) + " LEDs");
  }
  if (p.conditions.empty()) throw InputError(plan, "/conditions", "the plan has no conditions");
  // The session records the levels the dome shows: its 12-bit steps.
  for (auto& c : p.conditions)
    for (float& v : c.levels) v = float(std::lround(std::clamp(double(v), 0.0, 1.0) * dev::kDomeLevelMax)) / float(dev::kDomeLevelMax);
  return p;
}

// A session.json that a start wrote before it recorded the rig (prepareCapture was killed between
// Session::create and setDevices): no capture has run in it.
bool unfinishedStart(const fs::path& dir) {
  try {
    const Json doc = readJsonFile(dir / "session.json");
    return !(doc.contains("devices") && doc["devices"].is_object() && doc["devices"].contains("rig_file")) &&
           !fs::exists(dir / "journal.jsonl");
  } catch (const std::exception&) {
    return false;
  }
}

// The probe and the temporary files of atomic writes that a killed start can leave.
bool leftByAStart(const fs::path& p) {
  return p.filename() == ".write-test" || isAtomicWriteTemporary(p);
}

// Refuses an existing folder and proves the parent writable by creating the folder.
void claimFolder(const fs::path& out) {
  if (out.empty()) throw InputError("capture", "out", "no output folder given");
  std::error_code ec;
  if (fs::exists(out, ec)) {
    // A folder that holds no file at all, or only the session.json of a start killed before it
    // recorded its rig (nothing captured yet), is taken.
    bool empty = fs::is_directory(out, ec);
    for (auto it = fs::recursive_directory_iterator(out, ec); empty && !ec && it != fs::recursive_directory_iterator(); ++it)
      if (!it->is_directory() && !(it->path() == out / "session.json" && unfinishedStart(out)) && !leftByAStart(it->path()))
        empty = false;
    if (!empty)
      throw InputError(out.string(), {}, fs::exists(out / "session.json")
                                             ? "already holds a session (use --resume to continue an interrupted capture)"
                                             : "already exists and is not empty; a capture writes a new folder");
    fs::remove_all(out, ec);
  }
  if (!fs::create_directories(out, ec) || ec)
    throw IoError(out.string(), {}, "cannot create the folder: " + (ec ? ec.message() : std::string("unknown reason")));
  try {
    writeFileAtomic(out / ".write-test", "ok");
    fs::remove(out / ".write-test", ec);
  } catch (const IoError& e) {
    fs::remove_all(out, ec);
    throw IoError(out.string(), {}, "the folder is not writable: " + e.reason());
  }
}

}  // namespace

namespace {
// The session of a new capture on an open rig (the folder claimed by the caller).
void makeSession(PreparedCapture& pc, const CaptureRequest& req) {
  const Rig rig = scienceRig(pc.rig_file, pc.devices, pc.sim);
  const CapturePlan plan = loadPlan(req.plan, rig, *pc.devices.dome);
  checkExposures(plan, *pc.devices.camera, req.plan);
  Json sample = pc.sim ? pc.sim->scene().sampleJson() : Json::object();
  if (pc.sim) sample["simulated"] = true;
  sample["name"] = req.name.empty() ? (pc.sim ? "simulated " + sample.value("preset", std::string("sample")) : std::string("sample")) : req.name;
  if (!req.description.empty()) sample["description"] = req.description;
  std::optional<calibration::CalibrationFile> cal;
  if (!pc.rig_file.calibration.empty()) {
    const fs::path cdir = pc.rig_file.calibrationDir();
    try {
      cal.emplace(calibration::CalibrationFile::open(cdir));
      cal->checkRig(rig, "the rig file");
    } catch (const InputError& e) {
      throw InputError(pc.rig_file.file, "/calibration", std::string("the rig's calibration ") + cdir.string() + ": " + e.what());
    }
  }
  fs::remove(req.out);  // Session::create makes it again (it was only claimed)
  pc.session.emplace(Session::create(req.out, rig, plan, sample));
  Json devices = Json::object();
  devices["camera"] = sensorJson(pc.devices, pc.sim, rig);
  devices["dome"] = {{"driver", pc.devices.dome->driver().toStdString()}, {"leds", pc.devices.dome->ledCount()}};
  if (pc.devices.stage) devices["stage"] = {{"driver", pc.devices.stage->driver().toStdString()}};
  devices["rig_file"] = pc.rig_file.toJson();
  devices["rig_file_path"] = pc.rig_file.file;
  pc.session->setDevices(devices);
  // The rig's calibration (referenced from the rig file, checked before the session was made): the
  // session's rig becomes the calibrated one, with the calibration's provenance in session.json.
  if (cal) calibration::applyCalibrationToSession(*pc.session, *cal);
}

void removeUnstarted(const fs::path& out) {
  std::error_code ec;
  if (!fs::exists(out / "journal.jsonl", ec) || fs::file_size(out / "journal.jsonl", ec) == 0) fs::remove_all(out, ec);
}

// The rig file recorded in a capture's session.json.
dev::RigFile recordedRig(const Session& s, const fs::path& dir) {
  const Json& d = s.devices();
  const std::string where = (dir / "session.json").string();
  if (!d.is_object() || !d.contains("rig_file"))
    throw InputError(where, "/devices/rig_file",
                     unfinishedStart(dir) ? "this capture was stopped before it recorded its rig, so nothing was captured: "
                                            "run the capture again with --out (the folder is taken)"
                                          : "this session was not made by a capture (no rig recorded), so it cannot be resumed");
  return dev::RigFile::parse(d["rig_file"], where + "#/devices/rig_file");
}
}  // namespace

PreparedCapture prepareCapture(const CaptureRequest& req) {
  if (!(req.time_scale >= 0 && req.time_scale <= 1000)) throw InputError("capture", "time_scale", "must be in [0, 1000]");
  PreparedCapture pc;
  pc.rig_file = dev::RigFile::load(req.rig_file.empty() ? dev::defaultRigPath() : req.rig_file);
  if (req.plan != "standard" && !fs::exists(req.plan)) throw InputError(req.plan, {}, "no such plan file");
  claimFolder(req.out);
  try {
    pc.devices = openRig(pc.rig_file, req.time_scale, &pc.sim);
    makeSession(pc, req);
  } catch (...) {
    closeRig(pc.devices);
    removeUnstarted(req.out);
    throw;
  }
  return pc;
}

PreparedCapture openCaptureRig(const dev::RigFile& rig_file, double time_scale) {
  if (!(time_scale >= 0 && time_scale <= 1000)) throw InputError("capture", "time_scale", "must be in [0, 1000]");
  PreparedCapture pc;
  pc.rig_file = rig_file;
  pc.devices = openRig(pc.rig_file, time_scale, &pc.sim);
  return pc;
}

void createCaptureSession(PreparedCapture& pc, const CaptureRequest& req) {
  if (req.plan != "standard" && !fs::exists(req.plan)) throw InputError(req.plan, {}, "no such plan file");
  pc.session.reset();
  pc.resumed = false;
  claimFolder(req.out);
  try {
    makeSession(pc, req);
  } catch (...) {
    pc.session.reset();
    removeUnstarted(req.out);
    throw;
  }
}

void openCaptureSession(PreparedCapture& pc, const fs::path& dir) {
  pc.session.reset();
  Session s = Session::open(dir);
  (void)recordedRig(s, dir);  // a session made by a capture
  pc.session.emplace(std::move(s));
  pc.resumed = true;
}

PreparedCapture prepareResume(const fs::path& dir, double time_scale) {
  if (!(time_scale >= 0 && time_scale <= 1000)) throw InputError("capture", "time_scale", "must be in [0, 1000]");
  PreparedCapture pc;
  pc.resumed = true;
  pc.session.emplace(Session::open(dir));
  pc.rig_file = recordedRig(*pc.session, dir);
  if (!captureIncomplete(*pc.session)) log::info("capture", "every condition already has its HDR image");
  pc.devices = openRig(pc.rig_file, time_scale, &pc.sim);
  return pc;
}

}  // namespace md::capture
