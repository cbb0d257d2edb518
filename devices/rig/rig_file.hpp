#pragma once
// The rig file: which devices make up a rig and their settings (docs/devices.md).
//   {
//     "format": "microdome-rig", "version": 1,
//     "name": "simulated", "description": "...",
//     "calibration": "calibration/2026-12-24",   (optional: a calibration folder, relative to this file)
//     "devices": [
//       {"name": "camera", "kind": "camera", "driver": "sim",    "settings": {...}},
//       {"name": "dome",   "kind": "dome",   "driver": "serial", "settings": {"port": "/dev/ttyACM0"}},
//       {"name": "stage",  "kind": "stage",  "driver": "zaber",  "settings": {"port": "/dev/ttyUSB0"}}
//     ]
//   }
// At most one device of each kind; names unique. Errors name the file and the JSON pointer.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "devices/api/camera.hpp"
#include "devices/api/driver_registry.hpp"
#include "devices/api/light_dome.hpp"
#include "devices/api/stage.hpp"

namespace md::dev {

struct RigFile {
  std::string name;
  std::string description;
  std::vector<DeviceSpec> devices;
  std::string calibration;  // the rig's calibration folder as written ("" = none)
  std::string file;  // where it was read from ("" for parsed text)

  // The calibration folder, resolved against the rig file's folder; empty when there is none.
  std::filesystem::path calibrationDir() const;

  static RigFile load(const std::filesystem::path& path);            // md::InputError / md::IoError
  static RigFile parse(const Json& doc, const std::string& file);    // md::InputError
  const DeviceSpec* find(DeviceKind kind) const;
  Json toJson() const;
};

// The devices of a rig, created but not opened. Owns them.
struct RigDevices {
  std::unique_ptr<Camera> camera;
  std::unique_ptr<LightDome> dome;
  std::unique_ptr<Stage> stage;
  std::vector<Device*> all() const;
};

// Registers every driver compiled in (idempotent).
void registerBuiltinDrivers();
// Creates the rig's devices through the driver registry (md::InputError for unknown drivers or bad
// settings, naming the file and field).
RigDevices createRig(const RigFile& rig);

// The default rig: $MICRODOME_RIG if set, else the installed share/microdome/rigs/simulated.json,
// else the source tree's resources/rigs/simulated.json.
std::filesystem::path defaultRigPath();
// resources/rigs (installed or source), for listing the shipped rigs.
std::filesystem::path rigsDirectory();

}  // namespace md::dev
