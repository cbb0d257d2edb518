#pragma once
// Everything a capture needs before its first frame, checked before any frame is taken: the rig
// file (known drivers, a camera and a dome), the devices opened, the plan (LEDs the dome has,
// exposures within the camera's limits), the output folder (new and writable). The session is
// created with the rig file stored whole in session.json (/devices/rig_file), so `capture --resume`
// needs only the folder.
#include <filesystem>
#include <optional>
#include <string>

#include "core/session/session.hpp"
#include "devices/rig/rig_file.hpp"

namespace md::dev {
class SimWorld;
}

namespace md::capture {

struct CaptureRequest {
  std::filesystem::path rig_file;   // empty: the default rig (md::dev::defaultRigPath())
  std::filesystem::path out;        // the new session folder; must not exist
  std::string plan = "standard";    // "standard" or a plan JSON file (CapturePlan::toJson's format)
  std::string name;                 // the sample's name
  std::string description;
  double time_scale = 1.0;          // simulated rig: every device wait times this (0 = none)
};

// A rig opened for a capture, and its session.
struct PreparedCapture {
  dev::RigFile rig_file;
  dev::RigDevices devices;
  std::optional<Session> session;
  dev::SimWorld* sim = nullptr;  // the simulated world when the camera is simulated
  bool resumed = false;
};

// Creates the session for a new capture. Throws md::InputError (rig, plan, exposures, folder),
// md::IoError (an unwritable folder) or md::dev::DeviceFailure (a device that does not open); in
// every case nothing is left behind.
PreparedCapture prepareCapture(const CaptureRequest& request);

// Opens an interrupted capture's session and its rig (from session.json) again.
PreparedCapture prepareResume(const std::filesystem::path& session_dir, double time_scale = 1.0);

// The same in two steps, for captures of several sessions on one rig (a mosaic's tiles): the rig
// opened once (rig.session empty; the checks of prepareCapture's rig), then a session made on it
// (request.rig_file is ignored: the open rig's file is recorded) or an interrupted one opened again.
// createCaptureSession removes what it made on refusal and leaves the rig open.
PreparedCapture openCaptureRig(const dev::RigFile& rig_file, double time_scale = 1.0);
void createCaptureSession(PreparedCapture& rig, const CaptureRequest& request);
void openCaptureSession(PreparedCapture& rig, const std::filesystem::path& session_dir);

// True when the session's plan has conditions without a journalled HDR image.
bool captureIncomplete(const Session& s);

// Closes the rig's devices (never throws).
void closeRig(dev::RigDevices& devices);

// The simulated world behind a rig's camera, or nullptr when the camera is not simulated.
dev::SimWorld* simulatedWorld(const dev::RigDevices& devices);

}  // namespace md::capture
