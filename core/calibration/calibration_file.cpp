#include "core/calibration/calibration_file.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>

#include "core/session/session.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "core/session/journal.hpp"
#include "microdome/version.hpp"

namespace fs = std::filesystem;

namespace md::calibration {
namespace {
constexpr const char* kFormat = "microdome-calibration";
constexpr int kVersion = 1;

Eigen::Vector3d readVec(const JsonRef& j) {
  const auto a = j.vec3();
  return {a[0], a[1], a[2]};
}
}  // namespace

const std::vector<std::string>& CalibrationFile::sectionNames() {
  static const std::vector<std::string> n = {"lights", "stage", "intensity", "color", "resolution", "stray"};
  return n;
}

Json rigIdentity(const Rig& rig) {
  return {{"name", rig.name},
          {"light_model", rig.light_model == LightModel::Point ? "point" : "directional"},
          {"led_count", rig.lights.size()},
          {"camera", {{"width", rig.camera.width}, {"height", rig.camera.height}, {"pixel_pitch_um", rig.camera.pixel_pitch_um}}}};
}

CalibrationFile CalibrationFile::open(const fs::path& dir) {
  CalibrationFile f;
  f.dir_ = dir;
  const fs::path p = f.jsonPath();
  if (!fs::exists(p)) throw InputError(p.string(), {}, "no calibration here (calibration.json is missing)");
  f.doc_ = readJsonFile(p);
  const JsonRef j(f.doc_, p.string());
  if (j.strOr("format", "") != kFormat) j.fail("not a MicroDome calibration (format \"" + std::string(kFormat) + "\")");
  const long long v = j["version"].integer();
  if (v > kVersion) j["version"].fail("written by a newer MicroDome (version " + std::to_string(v) + ")");
  j["rig"].requireObject();
  (void)Rig::fromJson(j["nominal_rig"]);
  j["sections"].requireObject();
  for (auto it = f.doc_["sections"].begin(); it != f.doc_["sections"].end(); ++it) {
    const auto& names = sectionNames();
    if (std::find(names.begin(), names.end(), it.key()) == names.end())
      j["sections"][it.key()].fail("unknown calibration section \"" + it.key() + "\"");
    j["sections"][it.key()].requireObject();
  }
  return f;
}

CalibrationFile CalibrationFile::openOrCreate(const fs::path& dir, const Rig& nominal) {
  if (fs::exists(dir / "calibration.json")) {
    CalibrationFile f = open(dir);
    f.checkRig(nominal, dir.string());
    return f;
  }
  CalibrationFile f;
  f.dir_ = dir;
  f.doc_ = {{"format", kFormat},
            {"version", kVersion},
            {"revision", 0},
            {"created_utc", utcNowIso()},
            {"program", {{"name", kProgramName}, {"version", md::kVersion}}},
            {"rig", rigIdentity(nominal)},
            {"nominal_rig", nominal.toJson()},
            {"sections", Json::object()},
            {"history", Json::array()}};
  return f;
}

int CalibrationFile::revision() const { return doc_.value("revision", 0); }

Rig CalibrationFile::nominalRig() const { return Rig::fromJson(JsonRef(doc_["nominal_rig"], jsonPath().string(), "/nominal_rig")); }

bool CalibrationFile::has(const std::string& s) const { return doc_["sections"].contains(s); }

const Json& CalibrationFile::section(const std::string& s) const {
  if (!has(s)) throw InputError(jsonPath().string(), "/sections/" + s, "this calibration has no " + s + " section; run `microdome calibrate " + s + "` first");
  return doc_["sections"][s];
}

void CalibrationFile::setSection(const std::string& name, Json section) {
  const auto& names = sectionNames();
  if (std::find(names.begin(), names.end(), name) == names.end())
    throw InputError(jsonPath().string(), "/sections/" + name, "unknown calibration section");
  if (!section.is_object()) throw InputError(jsonPath().string(), "/sections/" + name, "a section must be an object");
  section["created_utc"] = utcNowIso();
  const Json before = doc_;
  doc_["sections"][name] = std::move(section);
  doc_["revision"] = revision() + 1;
  doc_["history"].push_back({{"revision", revision()}, {"section", name}, {"time_utc", utcNowIso()}, {"program_version", md::kVersion}});
  try {
    save();
  } catch (...) {
    doc_ = before;
    throw;
  }
}

void CalibrationFile::save() const {
  std::error_code ec;
  fs::create_directories(dir_ / "maps", ec);
  if (ec) throw IoError((dir_ / "maps").string(), {}, "cannot create folder: " + ec.message());
  writeFileAtomic(jsonPath(), doc_.dump(2) + "\n");
}

void CalibrationFile::checkRig(const Rig& rig, const std::string& where) const {
  const Json mine = doc_["rig"], theirs = rigIdentity(rig);
  auto differs = [&](const std::string& what, const Json& a, const Json& b) {
    if (a != b)
      throw InputError(jsonPath().string(), "/rig/" + what,
                       "this calibration was made for another rig (" + what + " " + a.dump() + ", but " + where + " has " + b.dump() + ")");
  };
  differs("name", mine.value("name", Json()), theirs["name"]);
  differs("light_model", mine.value("light_model", Json()), theirs["light_model"]);
  differs("led_count", mine.value("led_count", Json()), theirs["led_count"]);
  const Json mc = mine.value("camera", Json::object()), tc = theirs["camera"];
  differs("camera/width", mc.value("width", Json()), tc["width"]);
  differs("camera/height", mc.value("height", Json()), tc["height"]);
  if (std::abs(mc.value("pixel_pitch_um", 0.0) - tc["pixel_pitch_um"].get<double>()) > 1e-9)
    differs("camera/pixel_pitch_um", mc.value("pixel_pitch_um", Json()), tc["pixel_pitch_um"]);
}

Eigen::Matrix3d cameraToStage(const Eigen::Vector3d& n) {
  return Eigen::Quaterniond::FromTwoVectors(n.normalized(), Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Rig applyCalibration(const Rig& nominal, const CalibrationFile& cal) {
  cal.checkRig(nominal, "the rig");
  Rig r = nominal;
  const std::string file = cal.jsonPath().string();
  auto byId = [&](const char* sec) {
    std::map<int, JsonRef> m;
    const JsonRef leds = JsonRef(cal.doc(), file)["sections"][sec]["leds"];
    for (size_t i = 0; i < leds.size(); ++i) m.emplace(int(leds[i]["id"].integer()), leds[i]);
    return m;
  };
  if (cal.has("lights")) {
    const auto m = byId("lights");
    for (auto& l : r.lights) {
      auto it = m.find(l.id);
      if (it == m.end()) continue;  // not measured: nominal
      if (r.light_model == LightModel::Point) l.position_mm = readVec(it->second["position_mm"]);
      else if (it->second.has("direction")) l.direction = readVec(it->second["direction"]).normalized();
    }
  }
  if (cal.has("intensity")) {
    const auto m = byId("intensity");
    for (auto& l : r.lights) {
      auto it = m.find(l.id);
      if (it != m.end()) l.intensity_rgb = readVec(it->second["intensity_rgb"]);
    }
  }
  if (cal.has("stage")) {
    const Eigen::Vector3d n = readVec(JsonRef(cal.doc(), file)["sections"]["stage"]["normal"]);
    if (n.norm() < 1e-9) throw InputError(file, "/sections/stage/normal", "zero-length stage normal");
    const Eigen::Matrix3d R = cameraToStage(n);
    for (auto& l : r.lights) {
      l.position_mm = R * l.position_mm;
      l.direction = (R * l.direction).normalized();
    }
    r.camera.view = (R * r.camera.view).normalized();
  }
  return r;
}

void applyCalibrationToSession(Session& s, const CalibrationFile& cal) {
  const Json& prev = s.calibration();
  Rig nominal = s.rig();
  if (prev.is_object() && prev.contains("nominal_rig"))
    nominal = Rig::fromJson(JsonRef(prev["nominal_rig"], (s.dir() / "session.json").string(), "/calibration/nominal_rig"));
  cal.checkRig(nominal, (s.dir() / "session.json").string());
  const Rig calibrated = applyCalibration(nominal, cal);
  // Copy the calibration (calibration.json and its maps) into the session, so that the session
  // carries everything it was processed with: calibration/r<revision>/.
  const fs::path cdir = s.dir() / "calibration" / ("r" + std::to_string(cal.revision()));
  const fs::path dst = cdir / "calibration.json";
  std::error_code ec;
  fs::create_directories(cdir / "maps", ec);
  if (ec) throw IoError((cdir / "maps").string(), {}, "cannot create folder: " + ec.message());
  writeFileAtomic(dst, cal.doc().dump(2) + "\n");
  if (fs::is_directory(cal.dir() / "maps"))
    for (const auto& e : fs::directory_iterator(cal.dir() / "maps")) {
      if (!e.is_regular_file()) continue;
      fs::copy_file(e.path(), cdir / "maps" / e.path().filename(), fs::copy_options::overwrite_existing, ec);
      if (ec) throw IoError((cdir / "maps" / e.path().filename()).string(), {}, "cannot copy the calibration's map: " + ec.message());
    }
  Json sections = Json::array();
  for (const auto& n : CalibrationFile::sectionNames())
    if (cal.has(n)) sections.push_back(n);
  Json rec = {{"file", fs::absolute(cal.jsonPath()).lexically_normal().string()},
              {"copy", fs::relative(dst, s.dir()).string()},
              {"copy_dir", fs::relative(cdir, s.dir()).string()},
              {"revision", cal.revision()},
              {"sections", sections},
              {"applied_utc", utcNowIso()},
              {"nominal_rig", nominal.toJson()}};
  for (const char* keep : {"color", "resolution", "stray"})
    if (cal.has(keep)) rec[keep] = cal.section(keep);
  s.setRig(calibrated);
  s.setCalibration(rec);
  s.addHistory("calibrate apply", {{"calibration", rec["file"]}, {"revision", cal.revision()}, {"sections", sections}});
}

}  // namespace md::calibration
