#pragma once
// The calibration file (docs/session-format.md, "Calibration files"): a folder holding
// calibration.json and its maps (maps/*.exr), made by `microdome calibrate <part>` one section at a
// time, referenced from a rig file, and applied to sessions: the session's rig becomes the
// calibrated one and session.json's "calibration" records where it came from.
//
// calibration.json: {"format": "microdome-calibration", "version": 1, "revision": N,
//   "rig": {identity of the nominal rig}, "nominal_rig": {Rig}, "sections": {...}, "history": [...]}
// Sections (each {"created": time, "source": session or image, ...}):
//   lights     {"leds": [{"id", "position_mm": [x,y,z] (camera frame), ...}], ...}
//   stage      {"normal": [x,y,z] (camera frame), ...}
//   intensity  {"leds": [{"id", "intensity_rgb": [r,g,b]}] (relative, mean 1), "flat_field": "maps/..." , ...}
//   color      {"matrix": 3x3 (camera RGB -> linear sRGB), "space": "linear sRGB (D65)", ...}
//   resolution {"psf_sigma_px": [r,g,b], ...}
//   stray      {"zenith": f, "grazing": f, ...}
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/rig/rig.hpp"
#include "core/util/json_util.hpp"

namespace md {
class Session;
}

namespace md::calibration {

class CalibrationFile {
public:
  // The known section names, in the wizard's order.
  static const std::vector<std::string>& sectionNames();

  // Opens `dir`/calibration.json, or starts a new calibration of `nominal` there (written by the
  // first setSection). An existing file from another rig is refused (InputError naming the file).
  static CalibrationFile openOrCreate(const std::filesystem::path& dir, const Rig& nominal);
  // Opens and validates an existing one (format, version, sections).
  static CalibrationFile open(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path jsonPath() const { return dir_ / "calibration.json"; }
  std::filesystem::path mapPath(const std::string& name) const { return dir_ / "maps" / name; }
  int revision() const;
  const Json& doc() const { return doc_; }
  Rig nominalRig() const;

  bool has(const std::string& section) const;
  const Json& section(const std::string& section) const;  // InputError when absent
  // Stores one section (replacing an earlier one), bumps the revision, appends to its history and
  // saves atomically. `section` must be one of sectionNames().
  void setSection(const std::string& name, Json section);

  // InputError naming this calibration's file when `rig` is not the rig it was made for (LED count,
  // light model, camera size and pitch, rig name).
  void checkRig(const Rig& rig, const std::string& where) const;

private:
  std::filesystem::path dir_;
  Json doc_;
  void save() const;
};

// The identity a calibration file records of its rig (name, light model, LED count, camera).
Json rigIdentity(const Rig& rig);

// The rotation taking camera-frame vectors into the stage frame for a stage normal measured in the
// camera frame (the smallest rotation taking `stage_normal` to +z).
Eigen::Matrix3d cameraToStage(const Eigen::Vector3d& stage_normal);

// The nominal rig with the calibration applied: LED positions (lights) and intensities
// (intensity), then every light and the view rotated into the stage frame (stage). Sections that
// are absent leave the nominal values.
Rig applyCalibration(const Rig& nominal, const CalibrationFile& cal);

// Re-processes a session with a calibration: session.json's rig becomes applyCalibration(nominal),
// where nominal is the rig recorded when the session was first calibrated (or its current rig);
// session.json's "calibration" records the file, revision, sections and the nominal rig;
// calibration.json is copied into the session's calibration/ folder; a history entry is added.
// Refuses a calibration from another rig.
void applyCalibrationToSession(Session& session, const CalibrationFile& cal);

}  // namespace md::calibration
