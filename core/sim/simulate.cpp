#include "core/sim/simulate.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <cmath>
#include <map>
#include <opencv2/core/utility.hpp>
#include <random>
#include <optional>
#include <set>

#include "core/hdr/hdr_merge.hpp"
#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/rig/dome_layout.hpp"
#include "core/session/session.hpp"
#include "core/sim/targets.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"
#include "microdome/version.hpp"

namespace md::sim {

namespace fs = std::filesystem;

void SimOptions::validate() const {
  plan.validate();
  render.validate();
  sensor.validate();
  drift.validate();
  defocus.validate();
  rig_perturbation.validate();
  if (point_lights == 0 || point_lights < -1) throw InputError("simulate", "lights", "must be 'all' or a positive count");
  if (!(led_intensity_spread >= 0 && led_intensity_spread < 0.5))
    throw InputError("simulate", "led_intensity_spread", "must be in [0, 0.5)");
  if (!(led_colour_spread >= 0 && led_colour_spread < 0.5))
    throw InputError("simulate", "led_colour_spread", "must be in [0, 0.5)");
  if (!(pixel_pitch_um > 0)) throw InputError("simulate", "pixel_pitch_um", "must be positive");
  if (!(accumulator_budget_mb > 0)) throw InputError("simulate", "accumulator_budget_mb", "must be positive");
  if (extra_margin_px < 0 || extra_margin_px > 4096) throw InputError("simulate", "extra_margin_px", "must be 0 .. 4096 px");
}

Json SimOptions::toJson() const {
  Json j = {{"point_lights", point_lights},
          {"plan", {{"point_lights", plan.point_lights}, {"sh_patterns", plan.sh_patterns}, {"dark", plan.dark},
                    {"all_on_every", plan.all_on_every}, {"exposures_us", plan.exposures_us},
                    {"seconds_per_frame", plan.seconds_per_frame}}},
          {"render", {{"led_dn_per_s", render.led_dn_per_s}, {"shadows", render.shadows}, {"stray_light", render.stray_light},
                      {"stray_zenith", render.stray_zenith}, {"stray_grazing", render.stray_grazing}}},
          {"sensor", sensor.toJson()},
          {"drift", {{"max_px", drift.max_px}, {"max_rotation_deg", drift.max_rotation_deg}, {"knots", drift.knots}}},
          {"defocus", {{"enabled", defocus.enabled}, {"stage_z_um", defocus.stage_z_um}, {"focus_z_um", defocus.focus_z_um},
                       {"depth_of_field_um", defocus.depth_of_field_um}, {"sigma_px_per_um", defocus.sigma_px_per_um}}},
          {"led_intensity_spread", led_intensity_spread},
          {"led_colour_spread", led_colour_spread},
          {"rig_perturbation", rig_perturbation.toJson()},
          {"pixel_pitch_um", pixel_pitch_um},
          {"material_override", material_override},
          {"keep_frames", keep_frames}};
  if (object_px > 0) {
    j["object_px"] = object_px;
    j["origin_px"] = {origin_px.x, origin_px.y};
    j["extra_margin_px"] = extra_margin_px;
    j["capture_seed"] = capture_seed;
  }
  return j;
}

Rig simulatedRig(int size, unsigned long long seed, const SimOptions& opt) {
  Rig rig;
  rig.name = "simulated";
  rig.lights = defaultDomeLayout();
  rig.camera.width = size;
  rig.camera.height = size;
  rig.camera.pixel_pitch_um = opt.pixel_pitch_um;
  rig.camera.bit_depth = opt.sensor.bit_depth;
  std::mt19937_64 rng(mixSeed(seed, 0x1ed5));
  auto normal = [&]() {
    const double u = (double(rng() >> 11) + 0.5) / 9007199254740992.0, v = (double(rng() >> 11) + 0.5) / 9007199254740992.0;
    return std::sqrt(-2 * std::log(u)) * std::cos(2 * 3.14159265358979323846 * v);
  };
  if (opt.rig_perturbation.enabled()) return rig;
  for (auto& l : rig.lights) {
    const double b = std::max(0.5, 1.0 + opt.led_intensity_spread * normal());
    for (int c = 0; c < 3; ++c) l.intensity_rgb[c] = b * std::max(0.5, 1.0 + opt.led_colour_spread * normal());
  }
  return rig;
}

RigTruth simulatedRigTruth(int size, unsigned long long seed, const SimOptions& opt) {
  return makeRigTruth(simulatedRig(size, seed, opt), opt.rig_perturbation);
}

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

int marginFor(const SimOptions& opt, int size, const cv::Mat* height = nullptr) {
  const int psf = psfMargin(simulatedRigTruth(size, 1, opt));
  if (!opt.drift.enabled() && !opt.defocus.enabled) return psf;
  double m = psf;
  if (opt.drift.enabled()) {
    const double halfDiag = size * 0.7072;
    m += opt.drift.max_px + opt.drift.max_rotation_deg * 3.14159265358979323846 / 180.0 * halfDiag + 6.0;
  }
  if (opt.defocus.enabled) {
    double s = opt.defocus.sigma_px_per_um * (std::abs(opt.defocus.stage_z_um - opt.defocus.focus_z_um) + 60.0);
    if (height) s = maxDefocusSigma(*height, opt.defocus);
    m += 3.0 * s + 2.0;
  }
  return int(std::ceil(m));
}

// Picks N LED indices spread evenly over 0..K-1.
std::vector<int> spreadLeds(int K, int N) {
  std::vector<int> v;
  if (N <= 0 || N >= K) {
    for (int k = 0; k < K; ++k) v.push_back(k);
    return v;
  }
  for (int i = 0; i < N; ++i) v.push_back(int(std::floor((i + 0.5) * K / double(N))));
  return v;
}

}  // namespace

void writeGroundTruth(Session& s, const Sample& sample, const Json& driftDoc, const RigTruth* truth) {
  const fs::path gt = s.groundTruthDir();
  std::error_code ec;
  fs::create_directories(gt, ec);
  if (ec) throw IoError(gt.string(), {}, "cannot create folder: " + ec.message());
  const cv::Rect f = sample.field();
  writeExr(gt / "normals.exr", sample.normals()(f).clone(), {false, {{"microdome.frame", "stage: x right, y up, z toward the camera"}}, {}});
  writeExr(gt / "height_um.exr", sample.height_um(f).clone(), {false, {{"microdome.units", "um"}}, {}});
  writePng8(gt / "material_ids.png", sample.material_id(f).clone());
  // Per-pixel diffuse albedo (rhoD of the pixel's material), a convenience for photometric-stereo checks.
  cv::Mat alb(f.size(), CV_32FC3);
  for (int r = 0; r < f.height; ++r)
    for (int c = 0; c < f.width; ++c) {
      const Material& m = sample.materials[sample.material_id.at<uint8_t>(r + f.y, c + f.x)];
      alb.at<cv::Vec3f>(r, c) = cv::Vec3f(float(m.rgb[0].rhoD), float(m.rgb[1].rhoD), float(m.rgb[2].rhoD));
    }
  writeExr(gt / "albedo.exr", alb, {false, {{"microdome.meaning", "SGD rhoD per pixel (diffuse albedo)"}}, {}});
  Json mats = Json::array();
  for (size_t i = 0; i < sample.materials.size(); ++i) {
    Json m = sample.materials[i].toJson();
    m["id"] = int(i);
    const Eigen::Vector3d a = sample.materials[i].hemisphericalAlbedo();
    m["hemispherical_albedo_rgb"] = {a.x(), a.y(), a.z()};
    mats.push_back(m);
  }
  writeJsonFile(gt / "materials.json",
                {{"model", "merl-sgd"},
                 {"equations", "f = (rhoD + rhoS F(cos td) D(cos th) G1(i) G1(o) / (i.z o.z)) / pi; see docs/simulator.md"},
                 {"materials", mats}});
  writeJsonFile(gt / "sample.json", sample.toJson());
  writeJsonFile(gt / "drift.json", driftDoc);
  if (truth && truth->perturbed()) writeJsonFile(gt / "rig_truth.json", truth->toJson());
}

SimReport simulateSession(const fs::path& out_dir, const std::string& preset, int size, unsigned long long seed,
                          const SimOptions& opt, const ProgressFn& progress, const CancelToken* cancel) {
  const auto tStart = Clock::now();
  opt.validate();
  SimReport rep;
  ProgressTracker tracker(progress);
  auto report = [&](double f, const std::string& t) {
    if (progress) tracker.report(f, t);
  };
  auto checkCancel = [&]() {
    if (cancel) cancel->check();
  };

  SampleSpec spec;
  spec.preset = preset;
  spec.size = size;
  spec.seed = seed;
  spec.pixel_pitch_um = opt.pixel_pitch_um;
  spec.material_override = opt.material_override;
  spec.object_px = opt.object_px;
  spec.origin_px = opt.origin_px;
  spec.validate();
  report(0.0, "building sample " + preset);
  // The capture's own randomness (noise, drift); the sample and the rig come from `seed`.
  const unsigned long long cseed0 = opt.capture_seed != 0 ? opt.capture_seed : seed;
  // The margin depends on the height range for defocus: build once without it to measure.
  spec.margin_px = marginFor(opt, size) + opt.extra_margin_px;
  Sample sample = makeSample(spec);
  if (opt.defocus.enabled) {
    const int m2 = marginFor(opt, size, &sample.height_um) + opt.extra_margin_px;
    if (m2 > spec.margin_px) {
      spec.margin_px = m2;
      sample = makeSample(spec);
    }
  }

  // ---- session: create or resume ----
  Json sampleDoc = sample.toJson();
  sampleDoc["name"] = "simulated " + preset;
  sampleDoc["simulated"] = true;
  sampleDoc["margin_px"] = spec.margin_px;
  sampleDoc["rig_perturbation_seed"] = opt.rig_perturbation.seed;
  std::optional<Session> sess;
  if (fs::exists(out_dir / "session.json")) {
    sess.emplace(Session::open(out_dir));
    const Json& sd = sess->sample();
    if (!sd.is_object() || sd.value("preset", "") != preset || sd.value("seed", 0ull) != seed || sd.value("size", 0) != size ||
        sd.value("material_override", std::string()) != opt.material_override ||
        sd.value("rig_perturbation_seed", 0ull) != opt.rig_perturbation.seed ||
        sd.value("object_px", 0) != opt.object_px ||
        (opt.object_px > 0 && sd.value("origin_px", Json::array()) != sampleDoc["origin_px"]))
      throw InputError((out_dir / "session.json").string(), "sample",
                       "this folder holds a different simulation (preset " + sd.value("preset", std::string("?")) +
                           ", seed " + std::to_string(sd.value("seed", 0ull)) + ", size " +
                           std::to_string(sd.value("size", 0)) + "); choose another --out folder");
    log::info("sim", "resuming the simulation in " + out_dir.string());
  } else {
    Rig rig = simulatedRig(size, seed, opt);
    StandardPlanOptions po = opt.plan;
    CapturePlan plan = standardCapturePlan(rig, po);
    if (opt.point_lights > 0) {
      const auto keep = spreadLeds(int(rig.lights.size()), opt.point_lights);
      const std::set<int> ks(keep.begin(), keep.end());
      std::vector<LightCondition> c2;
      for (auto& c : plan.conditions)
        if (c.kind != ConditionKind::Point || ks.count(c.led)) c2.push_back(c);
      plan.conditions = std::move(c2);
    }
    sess.emplace(Session::create(out_dir, rig, plan, sampleDoc));
    Json dev = Json::object();
    dev["camera"] = opt.sensor.toJson();
    dev["camera"]["driver"] = "simulated";
    dev["dome"] = {{"driver", "simulated"}, {"leds", rig.lights.size()}};
    sess->setDevices(dev);
  }
  Session& S = *sess;
  const Rig& rig = S.rig();
  const CapturePlan& plan = S.plan();
  rep.conditions_total = int(plan.conditions.size());

  // ---- drift over the capture ----
  double t0 = 0, t1 = 0, tRef = 0;
  bool haveRef = false;
  std::string refId;
  for (const auto& c : plan.conditions) {
    t1 = std::max(t1, c.time_s);
    if (!haveRef && c.kind == ConditionKind::AllOn) {
      tRef = c.time_s;
      refId = c.id;
      haveRef = true;
    }
  }
  const DriftModel drift(opt.drift, t0, t1, tRef, mixSeed(cseed0, 0xd71f));
  Json driftDoc = {{"convention", "reference (ground truth) pixel p maps to frame pixel R(rot)(p - c) + c + (dx, dy), "
                                  "c = ((w-1)/2, (h-1)/2), R = [cos sin; -sin cos] in (col,row); as md::reg::RigidTransform"},
                   {"reference", refId},
                   {"max_px", opt.drift.max_px},
                   {"max_rotation_deg", opt.drift.max_rotation_deg},
                   {"center_px", {(size - 1) * 0.5, (size - 1) * 0.5}}};
  Json dconds = Json::object();
  for (const auto& c : plan.conditions) {
    const DriftSample d = drift.at(c.time_s);
    dconds[c.id] = {{"dx_px", d.dx_px}, {"dy_px", d.dy_px}, {"rotation_deg", d.rotation_deg}, {"time_s", c.time_s}};
  }
  driftDoc["conditions"] = dconds;
  // The rig the light really comes from: the session's rig unless the rig is perturbed.
  const RigTruth truth = makeRigTruth(rig, opt.rig_perturbation);
  writeGroundTruth(S, sample, driftDoc, &truth);

  // ---- what is left to do ----
  std::vector<const LightCondition*> todo;
  for (const auto& c : plan.conditions) {
    if (S.hasHdr(c.id)) ++rep.conditions_skipped;
    else todo.push_back(&c);
  }
  if (todo.empty()) {
    rep.seconds = since(tStart);
    report(1.0, "nothing to do: every condition has its HDR image");
    return rep;
  }

  // The chrome ball is seen exactly along the camera's axis (ray-cast sub-samples); any other sample
  // through the view shear of its heights (empty unless the stage is tilted).
  const bool ballInView = castChromeBallForView(sample, truth.stage_frame.camera.view);
  const Renderer renderer(sample, truth.stage_frame, opt.render);
  const cv::Mat shear = ballInView ? cv::Mat() : viewShearMap(sample.height_um, truth.stage_frame);
  const size_t K = rig.lights.size();
  const cv::Size field(size, size);
  std::map<std::string, int> planIndex;
  for (size_t i = 0; i < plan.conditions.size(); ++i) planIndex[plan.conditions[i].id] = int(i);

  hdr::MergeOptions mo;
  mo.sensor = hdr::sensorFromSession(S);
  // Dark current: use the dark frame (longest exposure) for subtraction when the sensor has any.
  const bool useDark = opt.sensor.dark_current_dn_per_s > 0;

  int done = 0;
  const int totalWork = int(todo.size());
  // A writer thread merges the brackets and writes frames/ and hdr/ (the session is touched only by
  // it until it is joined), overlapping disk and compression with rendering. Bounded queue.
  struct Job {
    const LightCondition* c;
    std::vector<double> ex;
    std::vector<cv::Mat> frames;
  };
  std::mutex qm;
  std::condition_variable qcv;
  std::deque<Job> queue;
  bool closed = false;
  std::exception_ptr writerError;
  std::atomic<int> written{0};
  constexpr size_t kQueueMax = 3;
  std::thread writer([&]() {
    for (;;) {
      Job job;
      {
        std::unique_lock<std::mutex> lk(qm);
        qcv.wait(lk, [&] { return closed || !queue.empty(); });
        if (queue.empty()) return;
        job = std::move(queue.front());
        queue.pop_front();
      }
      qcv.notify_all();
      try {
        const LightCondition& c = *job.c;
        const auto& ex = job.ex;
        auto t = Clock::now();
        if (opt.keep_frames) {
          const double dur = opt.plan.seconds_per_frame;
          for (size_t e = 0; e < ex.size(); ++e) {
            FrameInfo fi{c.id, ex[e], c.time_s + (double(e) - 0.5 * double(ex.size() - 1)) * dur};
            S.writeFrame(fi, job.frames[e]);
          }
          rep.write_seconds += since(t);
        }
        t = Clock::now();
        hdr::MergeOptions m2 = mo;
        m2.condition = c.id;
        m2.dark_bracket = c.kind == ConditionKind::Dark;
        hdr::MergeResult mr;
        if (useDark && c.kind != ConditionKind::Dark) {
          const cv::Mat dark = simulateFrame(cv::Mat::zeros(field, CV_32FC3), ex.back(), opt.sensor, mixSeed(cseed0, 0xda4c));
          mr = hdr::mergeBracket(job.frames, ex, m2, dark, ex.back());
        } else {
          mr = hdr::mergeBracket(job.frames, ex, m2);
        }
        rep.merge_seconds += since(t);
        for (const auto& w : mr.warnings) rep.warnings.push_back(c.id + ": " + w);
        t = Clock::now();
        HdrInfo info;
        info.condition = c.id;
        info.exposures_us = ex;
        info.time_s = c.time_s;
        info.dynamic_range_db = mr.dynamic_range_db;
        info.invalid_fraction = mr.invalid_fraction;
        S.writeHdr(info, mr.image);  // half floats, scaled by a power of two when brighter than the half range
        rep.write_seconds += since(t);
        ++written;
      } catch (...) {
        std::lock_guard<std::mutex> lk(qm);
        if (!writerError) writerError = std::current_exception();
        closed = true;
        queue.clear();
        qcv.notify_all();
        return;
      }
    }
  });
  auto stopWriter = [&]() {
    {
      std::lock_guard<std::mutex> lk(qm);
      closed = true;
    }
    qcv.notify_all();
    if (writer.joinable()) writer.join();
  };
  auto rethrowWriter = [&]() {
    std::lock_guard<std::mutex> lk(qm);
    if (writerError) std::rethrow_exception(writerError);
  };

  auto finish = [&](const LightCondition& c, const cv::Mat& padded) {
    checkCancel();
    auto t = Clock::now();
    cv::Mat img = opt.defocus.enabled ? applyDefocus(padded, sample.height_um, opt.defocus) : padded;
    img = applyViewShear(img, shear);
    img = applyPsf(img, truth);
    img = warpToFrame(img, spec.margin_px, field, drift.at(c.time_s));
    applyCameraResponse(img, truth);
    rep.render_seconds += since(t);
    t = Clock::now();
    Job job{&c, plan.exposuresFor(c), {}};
    const std::uint64_t cseed = mixSeed(cseed0, std::uint64_t(planIndex[c.id]) + 0x5e55);
    for (size_t e = 0; e < job.ex.size(); ++e)
      job.frames.push_back(simulateFrame(img, job.ex[e], opt.sensor, mixSeed(cseed, e)));
    rep.sensor_seconds += since(t);
    {
      std::unique_lock<std::mutex> lk(qm);
      qcv.wait(lk, [&] { return closed || queue.size() < kQueueMax; });
      if (writerError) std::rethrow_exception(writerError);
      queue.push_back(std::move(job));
    }
    qcv.notify_all();
    ++done;
    report(double(written.load()) / totalWork, c.id + " (" + std::to_string(done) + " of " + std::to_string(totalWork) + ")");
  };

  // Point-light conditions by LED; pattern accumulators (all-on conditions share one).
  std::map<int, std::vector<const LightCondition*>> pointTodo;
  struct Acc {
    std::vector<float> levels;
    std::vector<const LightCondition*> conds;
  };
  std::vector<Acc> accs;
  std::vector<const LightCondition*> darkTodo;
  int allOnAcc = -1;
  for (const LightCondition* c : todo) {
    switch (c->kind) {
      case ConditionKind::Point: pointTodo[c->led].push_back(c); break;
      case ConditionKind::Dark: darkTodo.push_back(c); break;
      case ConditionKind::AllOn:
        if (allOnAcc < 0) {
          allOnAcc = int(accs.size());
          accs.push_back({std::vector<float>(K, 1.0f), {}});
        }
        accs[size_t(allOnAcc)].conds.push_back(c);
        break;
      case ConditionKind::Pattern: accs.push_back({c->levels, {c}}); break;
    }
  }

  try {
    for (const LightCondition* c : darkTodo) finish(*c, cv::Mat::zeros(renderer.paddedSize(), CV_32FC3));

    const double accMb = double(renderer.paddedSize().area()) * 12.0 / 1e6;
    const size_t perPass = std::max<size_t>(1, size_t(opt.accumulator_budget_mb / accMb));
    size_t accStart = 0;
    bool firstPass = true;
    while (firstPass || accStart < accs.size()) {
      const size_t accEnd = std::min(accs.size(), accStart + perPass);
      ++rep.passes;
      std::vector<cv::Mat> accImg(accEnd - accStart);
      for (auto& m : accImg) m = cv::Mat(renderer.paddedSize(), CV_32FC3, cv::Scalar::all(0));
      // LEDs in blocks: each block's images are rendered, added into the accumulators band by band
      // (cache-friendly: memory traffic on the accumulators falls by the block size), then the
      // block's point-light conditions are finished. Memory: block + accumulators, never all LEDs.
      constexpr size_t kBlock = 8;
      std::vector<size_t> needLeds;
      for (size_t k = 0; k < K; ++k) {
        bool needed = firstPass && pointTodo.count(int(k));
        for (size_t a = accStart; a < accEnd && !needed; ++a) needed = accs[a].levels[k] > 0;
        if (needed) needLeds.push_back(k);
      }
      for (size_t b0 = 0; b0 < needLeds.size(); b0 += kBlock) {
        checkCancel();
        const size_t b1 = std::min(needLeds.size(), b0 + kBlock);
        auto t = Clock::now();
        std::vector<cv::Mat> imgs(b1 - b0);
        for (size_t j = b0; j < b1; ++j) {
          renderer.addLed(needLeds[j], 1.0, imgs[j - b0]);
          ++rep.led_renders;
        }
        if (accEnd > accStart) {
          const int rows = renderer.paddedSize().height;
          const int rowLen = renderer.paddedSize().width * 3;
          cv::parallel_for_(cv::Range(0, (rows + 7) / 8), [&](const cv::Range& rr) {
            for (int band = rr.start; band < rr.end; ++band)
              for (int r = band * 8; r < std::min(rows, band * 8 + 8); ++r)
                for (size_t a = accStart; a < accEnd; ++a) {
                  float* dst = accImg[a - accStart].ptr<float>(r);
                  for (size_t j = b0; j < b1; ++j) {
                    const float w = accs[a].levels[needLeds[j]];
                    if (w <= 0) continue;
                    const float* src = imgs[j - b0].ptr<float>(r);
                    for (int i = 0; i < rowLen; ++i) dst[i] += w * src[i];
                  }
                }
          });
        }
        rep.render_seconds += since(t);
        if (firstPass)
          for (size_t j = b0; j < b1; ++j)
            if (pointTodo.count(int(needLeds[j])))
              for (const LightCondition* c : pointTodo[int(needLeds[j])]) finish(*c, imgs[j - b0]);
      }
      for (size_t a = accStart; a < accEnd; ++a)
        for (const LightCondition* c : accs[a].conds) finish(*c, accImg[a - accStart]);
      accStart = accEnd;
      firstPass = false;
    }
  } catch (...) {
    stopWriter();  // what was rendered is written; the session stays resumable
    throw;
  }
  stopWriter();
  rethrowWriter();
  rep.conditions_written = written.load();

  rep.seconds = since(tStart);
  S.addHistory("simulate", {{"preset", preset},
                            {"size", size},
                            {"seed", seed},
                            {"options", opt.toJson()},
                            {"conditions_written", rep.conditions_written},
                            {"conditions_skipped", rep.conditions_skipped},
                            {"seconds", rep.seconds}});
  report(1.0, "simulated " + std::to_string(rep.conditions_written) + " conditions");
  return rep;
}

}  // namespace md::sim
