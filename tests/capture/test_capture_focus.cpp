// Tall samples in the reflectance capture (FocusPlaneOptions, docs/focus.md): the focus planes chosen
// from a depth map, the per-pixel blend, and a capture of a simulated coin whose relief spans about
// five depths of field: with the option every lit condition's HDR image is closer to the scene's
// all-in-focus truth than the capture at one plane; a capture cancelled mid-way and resumed (without
// the option: the journal's planes are kept) gives the same HDR images as an uninterrupted one.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "capture/capture_test_util.hpp"
#include "core/focus/focus_planes.hpp"
#include "core/focus/stack_file.hpp"
#include "devices/capture/capture_engine.hpp"
#include "devices/capture/capture_options.hpp"
#include "devices/capture/capture_setup.hpp"
#include "devices/sim/physics_scene.hpp"
#include "devices_api/device_test_util.hpp"

using namespace md;
using namespace md::capture;
namespace fs = std::filesystem;

namespace {

// The coin at 12 um per pixel: a 0.77 mm field whose relief puts the in-focus stage Z of its pixels
// over about 20 um (-9.6 .. 9.8 um); a depth of field of 4 um and 0.3 px of blur per um beyond it.
dev::PhysicsSceneOptions tallScene() {
  dev::PhysicsSceneOptions s;
  s.preset = "coin";
  s.size = 64;
  s.seed = 1;
  s.pixel_pitch_um = 12.0;
  s.depth_of_field_um = 4.0;
  s.sigma_px_per_um = 0.3;
  s.drift_max_px = 0.0;
  return s;
}

fs::path tallRig(const fs::path& dir, const std::string& world) {
  const dev::PhysicsSceneOptions s = tallScene();
  const fs::path p = md::test::writeRig(dir, s.size, Json::object(), Json::object(), Json::object(), s.depth_of_field_um, s.preset,
                                        {{"pixel_pitch_um", s.pixel_pitch_um}, {"sigma_px_per_um", s.sigma_px_per_um}, {"drift_max_px", 0.0}});
  Json rig = readJsonFile(p);
  for (auto& d : rig["devices"]) d["settings"]["world"] = world;  // a world (and stage Z) of its own
  writeJsonFile(p, rig);
  return p;
}

struct Canceller : CaptureObserver {
  CaptureEngine* engine = nullptr;
  int frames = 0, cancel_at = -1;
  void frameCaptured(const std::string&, const dev::Frame&) override {
    if (++frames == cancel_at && engine) engine->cancel();
  }
};

CaptureReport captureWith(const fs::path& rig, const fs::path& plan, const fs::path& out, EngineOptions eo, int cancel_at = -1) {
  md::dev::test::app();
  CaptureRequest req;
  req.rig_file = rig;
  req.out = out;
  req.plan = plan.string();
  req.time_scale = 0.0;
  PreparedCapture pc = prepareCapture(req);
  Canceller obs;
  obs.cancel_at = cancel_at;
  CaptureEngine engine(pc.devices, *pc.session, eo, &obs, pc.sim);
  obs.engine = &engine;
  CaptureReport r;
  try {
    r = engine.run();
  } catch (...) {
    closeRig(pc.devices);
    throw;
  }
  closeRig(pc.devices);
  return r;
}

std::vector<float> levelsOf(const LightCondition& c, int leds) {
  std::vector<float> l(size_t(leds), 0.0f);
  if (c.kind == ConditionKind::AllOn) std::fill(l.begin(), l.end(), 1.0f);
  else if (c.kind == ConditionKind::Point) l[size_t(c.led)] = 1.0f;
  else if (c.kind == ConditionKind::Pattern)
    for (int k = 0; k < leds && k < int(c.levels.size()); ++k) l[size_t(k)] = std::round(std::clamp(c.levels[size_t(k)], 0.0f, 1.0f) * 4095.0f) / 4095.0f;
  return l;
}

// PSNR (dB) of `img` against `truth` with the truth's 99.9th percentile as the peak.
double psnr(const cv::Mat& truth, const cv::Mat& img) {
  cv::Mat t = truth.reshape(1).clone();
  std::vector<float> v(t.begin<float>(), t.end<float>());
  std::nth_element(v.begin(), v.begin() + long(0.999 * double(v.size() - 1)), v.end());
  const double peak = v[size_t(0.999 * double(v.size() - 1))];
  cv::Mat d;
  cv::subtract(img, truth, d);
  const double mse = cv::mean(d.mul(d))[0];
  return 10.0 * std::log10(peak * peak / std::max(mse, 1e-30));
}

}  // namespace

TEST(FocusPlanes, ChosenOneDepthOfFieldApartOverTheMeasuredRange) {
  // A depth ramp from -10 to 10 um with a few wild pixels of no confidence.
  cv::Mat depth(40, 100, CV_32F), conf(40, 100, CV_32F, cv::Scalar(1));
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c) depth.at<float>(r, c) = float(-10.0 + 20.0 * c / (depth.cols - 1));
  depth.at<float>(3, 3) = 500, conf.at<float>(3, 3) = 0;
  focus::PlaneChoiceOptions o;
  o.depth_of_field_um = 5;
  o.max_planes = 9;
  const focus::PlaneChoice pc = focus::choosePlanes(depth, conf, o);
  EXPECT_NEAR(pc.depth_lo_um, -9.8, 0.3);
  EXPECT_NEAR(pc.depth_hi_um, 9.8, 0.3);
  ASSERT_EQ(pc.planes_um.size(), 4u);  // ceil(19.6 / 5)
  EXPECT_NEAR(pc.planes_um.front(), pc.depth_lo_um + 0.5 * pc.spacing_um, 1e-9);
  EXPECT_LE(pc.spacing_um, o.depth_of_field_um);
  EXPECT_GE(pc.covered_fraction, 0.97);
  // Capped: fewer planes, wider apart; a range within one depth of field: one plane in its middle.
  o.max_planes = 2;
  EXPECT_EQ(focus::choosePlanes(depth, conf, o).planes_um.size(), 2u);
  o.depth_of_field_um = 50;
  const auto one = focus::choosePlanes(depth, conf, o);
  ASSERT_EQ(one.planes_um.size(), 1u);
  EXPECT_NEAR(one.planes_um[0], 0.0, 0.3);
  o.max_planes = 0;
  EXPECT_THROW(focus::choosePlanes(depth, conf, o), InputError);

  // The weights pick the nearest plane (smoothed across the boundary) and sum to 1; the blend falls
  // back to the other plane where the nearest one has no valid exposure.
  const std::vector<double> planes{-5, 5};
  const auto w = focus::planeWeights(depth, planes, 1.0);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NEAR(w[0].at<float>(20, 5), 1.0, 1e-6);
  EXPECT_NEAR(w[1].at<float>(20, 95), 1.0, 1e-6);
  cv::Mat sum = w[0] + w[1];
  double lo, hi;
  cv::minMaxLoc(sum, &lo, &hi);
  EXPECT_NEAR(lo, 1.0, 1e-5);
  EXPECT_NEAR(hi, 1.0, 1e-5);
  const cv::Mat a(depth.size(), CV_32FC3, cv::Scalar::all(1)), b(depth.size(), CV_32FC3, cv::Scalar::all(3));
  cv::Mat va(depth.size(), CV_8U, cv::Scalar(2)), vb(depth.size(), CV_8U, cv::Scalar(2));
  va.at<uchar>(20, 5) = 0;
  cv::Mat invalid;
  const cv::Mat out = focus::blendPlanes({a, b}, w, {va, vb}, &invalid);
  EXPECT_NEAR(out.at<cv::Vec3f>(20, 6)[0], 1.0, 1e-5);
  EXPECT_NEAR(out.at<cv::Vec3f>(20, 94)[0], 3.0, 1e-5);
  EXPECT_NEAR(out.at<cv::Vec3f>(20, 5)[0], 3.0, 0.01);  // plane 0 not valid there: plane 1's value
  EXPECT_EQ(invalid.at<uchar>(20, 5), 0);               // ... which is valid
  EXPECT_EQ(cv::countNonZero(invalid), 0);
}

TEST(CaptureFocusPlanes, TallSampleHdrImagesAreSharperWithThePlanes) {
  const fs::path d = md::test::freshDir("focus-planes");
  const fs::path plan = md::test::writePlan(d, 4);
  EngineOptions flat;
  const CaptureReport r1 = captureWith(tallRig(d, "focus-flat"), plan, d / "flat", flat);
  EngineOptions tall;
  tall.focus.max_planes = 8;
  tall.focus.range_um = 20;
  const CaptureReport r2 = captureWith(tallRig(d, "focus-tall"), plan, d / "tall", tall);

  // The stack covered -20 .. 20 um at DoF/2 and the planes cover the relief one DoF apart.
  EXPECT_EQ(r1.focus_stack_frames, 0);
  EXPECT_TRUE(r1.focus_planes_um.empty());
  EXPECT_EQ(r2.focus_stack_frames, 21);
  ASSERT_GE(r2.focus_planes_um.size(), 3u);
  for (size_t k = 1; k < r2.focus_planes_um.size(); ++k)
    EXPECT_LE(r2.focus_planes_um[k] - r2.focus_planes_um[k - 1], 4.0 + 1e-9);
  const dev::PhysicsScene scene(tallScene());
  double zlo, zhi;
  cv::minMaxLoc(scene.inFocusStageZ(), &zlo, &zhi);
  std::cerr << "in-focus Z " << zlo << " .. " << zhi << " um; planes " << Json(r2.focus_planes_um).dump() << "\n";
  // The planes' depths of field reach the true in-focus Z's 1st and 99th percentiles within half a
  // depth of field (the measured depth narrows the relief's extremes a little).
  auto pct = [](const cv::Mat& m, double p) {
    std::vector<float> v(m.begin<float>(), m.end<float>());
    std::sort(v.begin(), v.end());
    return double(v[size_t(p * double(v.size() - 1))]);
  };
  const cv::Mat tz = scene.inFocusStageZ();
  EXPECT_LE(r2.focus_planes_um.front() - 2.0, pct(tz, 0.01) + 2.0);
  EXPECT_GE(r2.focus_planes_um.back() + 2.0, pct(tz, 0.99) - 2.0);

  const Session s1 = Session::open(d / "flat", Session::Mode::ReadOnly), s2 = Session::open(d / "tall", Session::Mode::ReadOnly);
  for (const auto& p : s2.check()) ADD_FAILURE() << p.file << ": " << p.reason;
  EXPECT_FALSE(captureIncomplete(s2));
  EXPECT_TRUE(fs::exists(d / "tall/focus/depth_um.exr"));
  const focus::StackFile sf = focus::StackFile::load(d / "tall/focus/stack");  // a `focus fuse` folder, with the truth
  EXPECT_EQ(sf.frames.size(), 21u);
  EXPECT_TRUE(sf.truth_focus_z && fs::exists(d / "tall/focus/stack" / *sf.truth_focus_z));
  // Each lit condition's bracket at every plane; the dark frame at one.
  int extra = 0, plane_files = 0;
  for (const auto& c : s2.plan().conditions)
    if (c.kind != ConditionKind::Dark) extra += int(c.exposures_us.size() * (r2.focus_planes_um.size() - 1));
  EXPECT_EQ(r2.extra_plane_frames, extra);
  for (size_t k = 0; k < r2.focus_planes_um.size(); ++k)
    for (const auto& f : fs::directory_iterator(d / "tall/frames" / ("plane_" + std::to_string(k)))) plane_files += f.is_regular_file();
  EXPECT_EQ(plane_files, r2.frames_written - int(s2.plan().ofKind(ConditionKind::Dark).front()->exposures_us.size()));

  // Every lit condition's HDR image against the all-in-focus truth.
  double gain_min = 1e9, flat_mean = 0, tall_mean = 0;
  int n = 0;
  for (const auto& c : s2.plan().conditions) {
    if (c.kind == ConditionKind::Dark) continue;
    const cv::Mat truth = scene.allInFocusRadiance(levelsOf(c, scene.ledCount()), 0.0);
    const double p1 = psnr(truth, s1.readHdr(c.id)), p2 = psnr(truth, s2.readHdr(c.id));
    std::cerr << c.id << ": one plane " << p1 << " dB, " << r2.focus_planes_um.size() << " planes " << p2 << " dB\n";
    gain_min = std::min(gain_min, p2 - p1);
    flat_mean += p1, tall_mean += p2, ++n;
  }
  flat_mean /= n, tall_mean /= n;
  RecordProperty("one_plane_psnr_db", std::to_string(flat_mean));
  RecordProperty("planes_psnr_db", std::to_string(tall_mean));
  // Measured (7 planes): every condition 0.6 .. 8.6 dB closer, 5.8 dB on average (25.0 -> 30.8 dB).
  EXPECT_GT(gain_min, 0.3);
  EXPECT_GT(tall_mean, flat_mean + 4.0);
}

TEST(CaptureFocusPlanes, CancelledAndResumedEqualsUninterrupted) {
  const fs::path d = md::test::freshDir("focus-resume");
  const fs::path plan = md::test::writePlan(d, 2);
  EngineOptions tall;
  tall.focus.max_planes = 3;
  tall.focus.range_um = 16;
  captureWith(tallRig(d, "focus-whole"), plan, d / "whole", tall);
  EXPECT_THROW(captureWith(tallRig(d, "focus-cut"), plan, d / "cut", tall, 7), Cancelled);
  {
    // Resumed without the option: the journal's planes are kept.
    md::dev::test::app();
    PreparedCapture pc = prepareResume(d / "cut", 0.0);
    CaptureEngine engine(pc.devices, *pc.session, EngineOptions{}, nullptr, pc.sim);
    const CaptureReport r = engine.run();
    closeRig(pc.devices);
    EXPECT_EQ(r.focus_stack_frames, 0);
    EXPECT_EQ(r.focus_planes_um.size(), 3u);
  }
  const Session a = Session::open(d / "whole", Session::Mode::ReadOnly), b = Session::open(d / "cut", Session::Mode::ReadOnly);
  for (const auto& p : b.check()) ADD_FAILURE() << p.file << ": " << p.reason;
  int planes_events = 0;
  for (const Json& e : b.journal().entries()) planes_events += e.value("event", "") == "focus_planes";
  EXPECT_EQ(planes_events, 1);
  for (const auto& c : a.plan().conditions) {
    ASSERT_TRUE(b.hasHdr(c.id)) << c.id;
    EXPECT_EQ(cv::norm(a.readHdr(c.id), b.readHdr(c.id), cv::NORM_INF), 0.0) << c.id;
  }
}

TEST(CaptureFocusPlanes, ARigWithoutAZStageIsRefusedBeforeTheFirstFrame) {
  const fs::path d = md::test::freshDir("focus-nostage");
  const fs::path rig = tallRig(d, "focus-nostage");
  Json j = readJsonFile(rig);
  Json devices = Json::array();
  for (const auto& dev : j["devices"])
    if (dev["kind"] != "stage") devices.push_back(dev);
  j["devices"] = devices;
  writeJsonFile(rig, j);
  EngineOptions tall;
  tall.focus.max_planes = 3;
  try {
    captureWith(rig, md::test::writePlan(d, 2), d / "S", tall);
    ADD_FAILURE() << "no refusal";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Z axis"), std::string::npos) << e.what();
  }
  const Session s = Session::open(d / "S", Session::Mode::ReadOnly);
  EXPECT_EQ(s.journal().framesDone().size(), 0u);
  EXPECT_FALSE(fs::exists(d / "S/focus"));
}

TEST(CaptureFocusPlanes, OptionsAreDeclaredOnceAndChecked) {
  const OptionSpec* p = findEngineOption("focus-planes");
  ASSERT_NE(p, nullptr);
  EngineOptions o;
  setEngineOption(o, *p, "4");
  EXPECT_EQ(o.focus.max_planes, 4);
  EXPECT_THROW(setEngineOption(o, *p, "2.5"), InputError);
  EXPECT_THROW(setEngineOption(o, *findEngineOption("focus-range-um"), "0"), InputError);
  const Json j = engineOptionsToJson(o);
  EXPECT_EQ(j["focus-planes"], 4);
  EXPECT_EQ(engineOptionsFromJson(j, "test").focus.max_planes, 4);
  EXPECT_NE(engineOptionsUsage().find("--focus-planes N"), std::string::npos);
}
