#include <cmath>

#include "core/util/error.hpp"
#include "devices/api/driver_registry.hpp"
#include "devices/sim/sim_camera.hpp"
#include "devices/sim/sim_dome.hpp"
#include "devices/sim/sim_stage.hpp"

namespace md::dev {

namespace {
// The scene options of a rig's simulated world come from the camera's "scene" settings; the dome
// and stage only name the world.
PhysicsSceneOptions sceneOptions(const JsonRef& s) {
  PhysicsSceneOptions o;
  if (!s.has("scene")) return o;
  const JsonRef sc = s["scene"];
  o.preset = sc.strOr("preset", o.preset);
  o.size = static_cast<int>(sc.numOr("size", o.size));
  o.seed = static_cast<unsigned long long>(sc.numOr("seed", static_cast<double>(o.seed)));
  o.pixel_pitch_um = sc.numOr("pixel_pitch_um", o.pixel_pitch_um);
  o.drift_max_px = sc.numOr("drift_max_px", o.drift_max_px);
  o.drift_period_s = sc.numOr("drift_period_s", o.drift_period_s);
  o.focus_z_um = sc.numOr("focus_z_um", o.focus_z_um);
  o.depth_of_field_um = sc.numOr("depth_of_field_um", o.depth_of_field_um);
  o.sigma_px_per_um = sc.numOr("sigma_px_per_um", o.sigma_px_per_um);
  o.noise = sc.has("noise") ? sc["noise"].boolean() : o.noise;
  o.read_noise_dn = sc.numOr("read_noise_dn", o.read_noise_dn);
  o.black_level_dn = sc.numOr("black_level_dn", o.black_level_dn);
  o.led_dn_per_s = sc.numOr("led_dn_per_s", o.led_dn_per_s);
  o.margin_px = static_cast<int>(sc.numOr("margin_px", o.margin_px));
  o.object_px = static_cast<int>(sc.numOr("object_px", o.object_px));
  o.object_center_x_mm = sc.numOr("object_center_x_mm", o.object_center_x_mm);
  o.object_center_y_mm = sc.numOr("object_center_y_mm", o.object_center_y_mm);
  if (o.object_px != 0 && (o.object_px < o.size || o.object_px > 65536))
    sc["object_px"].fail("must be 0 (the object is the field) or from the field size to 65536 pixels");
  if (!std::isfinite(o.object_center_x_mm)) sc["object_center_x_mm"].fail("must be a number (mm)");
  if (!std::isfinite(o.object_center_y_mm)) sc["object_center_y_mm"].fail("must be a number (mm)");
  if (sc.has("perturbed_rig_seed")) {
    const long long rs = sc["perturbed_rig_seed"].integer();
    if (rs < 0) sc["perturbed_rig_seed"].fail("must be 0 (nominal rig) or a positive seed naming the physical rig");
    o.perturbed_rig_seed = static_cast<unsigned long long>(rs);
  }
  o.stage_tilt_deg = sc.numOr("stage_tilt_deg", o.stage_tilt_deg);
  o.numerical_aperture = sc.numOr("numerical_aperture", o.numerical_aperture);
  if (o.margin_px < -1 || o.margin_px > 1024) sc["margin_px"].fail("must be -1 (automatic) or 0..1024 pixels");
  if (o.size < 8 || o.size > 4096) sc["size"].fail("must be 8..4096 pixels");
  if (!(o.depth_of_field_um > 0)) sc["depth_of_field_um"].fail("must be positive");
  return o;
}

template <class F>
auto checked(const JsonRef& s, F&& f) {
  try {
    return f();
  } catch (const md::InputError& e) {
    s.fail(e.field() + ": " + e.reason());
  }
}
}  // namespace

void registerSimDrivers(DriverRegistry& r) {
  r.add(DeviceKind::Camera, "sim", "simulated camera rendering the simulated sample (core/sim)",
        [](const DeviceSpec& spec) -> std::unique_ptr<Device> {
          const JsonRef s = spec.settingsRef();
          SimCameraOptions o;
          o.exposure_us = s.numOr("exposure_us", o.exposure_us);
          o.gain_db = s.numOr("gain_db", o.gain_db);
          o.frame_rate_hz = s.numOr("frame_rate_hz", o.frame_rate_hz);
          o.readout_us = s.numOr("readout_us", o.readout_us);
          o.pixel_format = s.strOr("pixel_format", o.pixel_format);
          o.disconnect_after_frames = static_cast<int>(s.numOr("disconnect_after_frames", o.disconnect_after_frames));
          o.offline_s = s.numOr("offline_s", o.offline_s);
          checked(s, [&] { o.check(); return 0; });
          auto world = SimWorld::shared(s.strOr("world", "default"), sceneOptions(s));
          return std::make_unique<SimCamera>(QString::fromStdString(spec.name), world, o);
        });
  r.add(DeviceKind::LightDome, "sim", "simulated 374-LED dome with the real one's serial latency",
        [](const DeviceSpec& spec) -> std::unique_ptr<Device> {
          const JsonRef s = spec.settingsRef();
          SimDomeOptions o;
          o.baud = static_cast<int>(s.numOr("baud", o.baud));
          o.latch_ms = s.numOr("latch_ms", o.latch_ms);
          o.nak_after = static_cast<int>(s.numOr("nak_after", o.nak_after));
          o.nak_count = static_cast<int>(s.numOr("nak_count", o.nak_count));
          if (o.baud <= 0) s["baud"].fail("must be positive");
          return std::make_unique<SimDome>(QString::fromStdString(spec.name), SimWorld::shared(s.strOr("world", "default")), o);
        });
  r.add(DeviceKind::Stage, "sim", "simulated XYZ stage (speed, settle time, XY positioning error)",
        [](const DeviceSpec& spec) -> std::unique_ptr<Device> {
          const JsonRef s = spec.settingsRef();
          SimStageOptions o;
          o.z_min_um = s.numOr("z_min_um", o.z_min_um);
          o.z_max_um = s.numOr("z_max_um", o.z_max_um);
          o.speed_um_s = s.numOr("speed_um_s", o.speed_um_s);
          o.settle_ms = s.numOr("settle_ms", o.settle_ms);
          o.fail_moves = static_cast<int>(s.numOr("fail_moves", o.fail_moves));
          o.silent_after_moves = static_cast<int>(s.numOr("silent_after_moves", o.silent_after_moves));
          o.xy = s.has("xy") ? s["xy"].boolean() : o.xy;
          o.x_min_um = s.numOr("x_min_um", o.x_min_um);
          o.x_max_um = s.numOr("x_max_um", o.x_max_um);
          o.y_min_um = s.numOr("y_min_um", o.y_min_um);
          o.y_max_um = s.numOr("y_max_um", o.y_max_um);
          o.xy_speed_um_s = s.numOr("xy_speed_um_s", o.xy_speed_um_s);
          o.xy_settle_ms = s.numOr("xy_settle_ms", o.xy_settle_ms);
          o.xy_error_um = s.numOr("xy_error_um", o.xy_error_um);
          o.xy_seed = static_cast<unsigned long long>(s.numOr("xy_seed", static_cast<double>(o.xy_seed)));
          o.x_start_um = s.numOr("x_start_um", o.x_start_um);
          o.y_start_um = s.numOr("y_start_um", o.y_start_um);
          checked(s, [&] { o.check(); return 0; });
          return std::make_unique<SimStage>(QString::fromStdString(spec.name), SimWorld::shared(s.strOr("world", "default")), o);
        });
}

}  // namespace md::dev
