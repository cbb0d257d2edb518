// `microdome camera grab`: one frame from the rig's camera or an Aravis camera by id, written as a
// 16-bit TIFF (OpenCV). Values are the camera's own codes (0..2^bits-1, "stored as is"); Bayer
// frames are demosaiced to RGB first (--raw keeps the mosaic).
#include <QCoreApplication>
#include <filesystem>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "command.hpp"
#include "qt_app.hpp"
#include "core/util/error.hpp"
#include "devices/api/sync.hpp"
#include "devices/camera/aravis_camera.hpp"
#include "devices/rig/rig_file.hpp"

namespace md::cli {
namespace {

void writeTiff16(const std::filesystem::path& out, const cv::Mat& img16) {
  cv::Mat bgr = img16;
  if (img16.channels() == 3) cv::cvtColor(img16, bgr, cv::COLOR_RGB2BGR);
  // Atomic: write next to the target, then rename.
  const std::filesystem::path tmp = out.string() + ".part.tiff";
  bool ok = false;
  try {
    ok = cv::imwrite(tmp.string(), bgr);
  } catch (const cv::Exception& e) {
    throw md::IoError(out.string(), "", std::string("cannot write the TIFF: ") + e.what());
  }
  if (!ok) throw md::IoError(out.string(), "", "cannot write the TIFF (folder missing or not writable?)");
  std::error_code ec;
  std::filesystem::rename(tmp, out, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw md::IoError(out.string(), "", "cannot move the TIFF into place: " + ec.message());
  }
}

int runGrab(const std::vector<std::string>& argv) {
  const Args args(argv, {"raw"});
  args.allowOnly({"rig", "device", "exposure-us", "gain", "pixel-format", "out", "timeout-ms", "raw"});
  if (args.has("rig") && args.has("device")) throw UsageError("give --rig FILE or --device ID, not both");
  const std::filesystem::path out = args.require("out");
  const double exposure_us = args.number("exposure-us", -1);
  if (args.has("exposure-us") && !(exposure_us > 0)) throw UsageError("--exposure-us must be a positive number");
  const int timeout_ms = static_cast<int>(args.integer("timeout-ms", 5000));
  ensureApp();

  std::unique_ptr<dev::Camera> camera;
  dev::RigDevices rig;
  if (args.has("device")) {
    dev::AravisCameraOptions o;
    o.device_id = args.get("device");
    o.reconnect = false;
    camera = std::make_unique<dev::AravisCamera>("camera", o);
  } else {
    const auto path = args.has("rig") ? std::filesystem::path(args.get("rig")) : dev::defaultRigPath();
    rig = dev::createRig(dev::RigFile::load(path));
    if (!rig.camera) throw md::InputError(path.string(), "/devices", "the rig has no camera");
    camera = std::move(rig.camera);
  }
  dev::openSync(*camera, 20000);
  if (args.has("pixel-format")) dev::setPropertySync(*camera, dev::Camera::kPixelFormat, QString::fromStdString(args.get("pixel-format")));
  if (exposure_us > 0) dev::setPropertySync(*camera, dev::Camera::kExposure, exposure_us);
  if (args.has("gain")) dev::setPropertySync(*camera, dev::Camera::kGain, args.number("gain", 0));
  const dev::Frame f = dev::grabSync(*camera, timeout_ms);
  cv::Mat img = f.data;
  if (dev::pixelFormatIsBayer(f.format) && !args.has("raw")) img = dev::demosaicBayer(f.data, f.format);
  cv::Mat img16;
  img.convertTo(img16, img.channels() == 3 ? CV_16UC3 : CV_16UC1);
  writeTiff16(out, img16);
  std::cout << "wrote " << out.string() << ": " << f.width() << "x" << f.height() << " " << dev::pixelFormatName(f.format)
            << ", frame " << f.frame_id << ", exposure " << f.exposure_us << " us, gain " << f.gain << "\n";
  dev::closeSync(*camera, 3000);
  return kOk;
}

const Registrar reg({"camera grab", "grab one frame and write it as a 16-bit TIFF",
                     "usage: microdome camera grab [--rig FILE | --device ID] [--exposure-us N] [--gain G]\n"
                     "                             [--pixel-format F] [--timeout-ms N] [--raw] --out frame.tiff\n"
                     "  --rig FILE        the rig whose camera to use (default: the simulated rig)\n"
                     "  --device ID       an Aravis camera by id (see `microdome devices list`)\n"
                     "  --exposure-us N   exposure time in microseconds\n"
                     "  --gain G          gain in the camera's unit (dB, or raw for GainRaw cameras)\n"
                     "  --pixel-format F  Mono8, Mono12, Mono16, Bayer{RG,GR,GB,BG}{8,12,16}, RGB8 (RGB12: simulated)\n"
                     "  --raw             keep a Bayer mosaic as is (default: demosaiced to RGB)\n"
                     "The TIFF holds the camera's codes unscaled (0..4095 for 12-bit formats).\n"
                     "Exit 5 when the camera fails or does not answer.",
                     runGrab});

}  // namespace
}  // namespace md::cli
