// HDR assembly: synthetic brackets from a known radiance with the sensor's noise model.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "core/hdr/hdr_merge.hpp"
#include "core/util/error.hpp"

namespace fs = std::filesystem;
using namespace md;
using namespace md::hdr;

namespace {

// Raw 12-bit frame of radiance X (DN/s, CV_32FC1/C3) at exposure t_us: Poisson shot noise in electrons,
// Gaussian read noise, dark offset (bias + dark current · t), rounding and clipping.
cv::Mat simulate(const cv::Mat& X, double t_us, const SensorModel& s, std::mt19937& rng, double bias = 0,
                 double darkCurrent_dn_per_s = 0, bool noise = true) {
  cv::Mat raw(X.size(), CV_16UC(X.channels()));
  const float* x = X.ptr<float>();
  uint16_t* r = raw.ptr<uint16_t>();
  std::normal_distribution<double> read(0.0, s.read_noise_dn);
  const double t = t_us * 1e-6;
  for (size_t i = 0; i < X.total() * size_t(X.channels()); ++i) {
    const double mean_dn = x[i] * t + darkCurrent_dn_per_s * t;
    double dn = mean_dn;
    if (noise) {
      const double e = mean_dn * s.gain_e_per_dn;
      const double shot = e > 1e6 ? e + std::sqrt(e) * read(rng) / s.read_noise_dn
                                  : double(std::poisson_distribution<long long>(e)(rng));
      dn = shot / s.gain_e_per_dn + read(rng);
    }
    dn += bias;
    r[i] = uint16_t(std::clamp(std::round(dn), 0.0, s.full_well_dn()));
  }
  return raw;
}

// Radiance spanning ~5 decades, log-uniform over the image (DN/s).
cv::Mat radianceRamp(int w, int h, int ch, double lo, double hi) {
  cv::Mat X(h, w, CV_32FC(ch));
  for (int y = 0; y < h; ++y)
    for (int xx = 0; xx < w; ++xx)
      for (int c = 0; c < ch; ++c) {
        const double u = (y * w + xx) / double(w * h - 1);
        X.ptr<float>(y)[xx * ch + c] = float(lo * std::pow(hi / lo, u) * (1.0 + 0.1 * c));
      }
  return X;
}

const std::vector<double> kExp{250, 2000, 16000};

}  // namespace

TEST(HdrMerge, RecoversRadianceWithinNoiseWhereWellExposed) {
  SensorModel s;
  s.gain_e_per_dn = 8;  // 16000 e- at 2000 DN: 0.8 % shot noise per exposure
  s.read_noise_dn = 2;
  MergeOptions opt;
  opt.sensor = s;
  std::mt19937 rng(1);
  const cv::Mat X = radianceRamp(64, 64, 3, 1e3, 1.2e7);  // x1.2 in blue: 3600 DN at 250 µs
  std::vector<cv::Mat> frames;
  for (double e : kExp) frames.push_back(simulate(X, e, s, rng));
  const MergeResult r = mergeBracket(frames, kExp, opt);
  ASSERT_EQ(r.image.type(), CV_32FC3);
  ASSERT_EQ(r.valid_exposures.type(), CV_8U);
  // "Well exposed": the longest unsaturated exposure collects >= 1000 DN.
  double sumRel = 0, sumRel2 = 0, sumRelLongest2 = 0;
  int n = 0;
  for (int i = 0; i < int(X.total()) * 3; ++i) {
    const double x = X.ptr<float>()[i];
    double best = 0;
    int bestK = -1;
    for (int k = 0; k < 3; ++k)
      if (x * kExp[size_t(k)] * 1e-6 < 0.9 * s.full_well_dn()) best = x * kExp[size_t(k)] * 1e-6, bestK = k;
    if (best < 1000) continue;
    const double rel = r.image.ptr<float>()[i] / x - 1.0;
    const double longest =
        (frames[size_t(bestK)].ptr<uint16_t>()[i]) / (kExp[size_t(bestK)] * 1e-6) / x - 1.0;
    sumRel += rel;
    sumRel2 += rel * rel;
    sumRelLongest2 += longest * longest;
    ++n;
  }
  ASSERT_GT(n, 3000);
  const double bias = sumRel / n, rms = std::sqrt(sumRel2 / n), rmsLongest = std::sqrt(sumRelLongest2 / n);
  EXPECT_LT(std::abs(bias), 0.002) << "mean relative error";
  EXPECT_LT(rms, 0.01) << "RMS relative error where well exposed";
  // Noise-aware weighting is at least as good as the best single exposure.
  EXPECT_LE(rms, rmsLongest * 1.01);
  EXPECT_EQ(r.invalid_fraction, 0.0);
  // 1e3 .. 1.44e7 DN/s: 83.2 dB; the darkest estimates are noisy (16 DN at 16 ms), so a few dB more.
  const double trueDr = 20 * std::log10(1.2e7 * 1.2 / 1e3);
  EXPECT_GT(r.dynamic_range_db, trueDr - 0.5);
  EXPECT_LT(r.dynamic_range_db, trueDr + 6.0);
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
  ASSERT_EQ(r.ratio_checks.size(), 2u);
  for (const auto& rc : r.ratio_checks) {
    EXPECT_NEAR(rc.measured / rc.declared, 1.0, 0.01);
    EXPECT_GT(rc.pixels, 100);
  }
}

TEST(HdrMerge, SaturatedAndDarkPixelsAreExcludedAndFlagged) {
  SensorModel s;
  MergeOptions opt;
  opt.sensor = s;
  opt.check_exposures = false;
  // Four pixels: bright (valid only at 250 µs), all-saturated, too dark everywhere, mid.
  cv::Mat X(1, 4, CV_32FC1);
  X.at<float>(0) = 1e7f;   // 2500 DN at 250 µs, saturated at 2000 and 16000
  X.at<float>(1) = 1e8f;   // saturated in every exposure
  X.at<float>(2) = 100.f;  // 1.6 DN at 16 ms: below min_signal everywhere
  X.at<float>(3) = 1e5f;   // 25, 200, 1600 DN: all valid
  std::vector<cv::Mat> frames;
  std::mt19937 rng(2);
  for (double e : kExp) frames.push_back(simulate(X, e, s, rng, 0, 0, false));
  const MergeResult r = mergeBracket(frames, kExp, opt);
  EXPECT_EQ(r.valid_exposures.at<uint8_t>(0), 1);
  EXPECT_NEAR(r.image.at<float>(0), 1e7, 1e7 * 0.001);
  EXPECT_EQ(r.valid_exposures.at<uint8_t>(1), 0);
  // Fallback: the shortest exposure's clipped value (a lower bound).
  EXPECT_NEAR(r.image.at<float>(1), 4095 / 250e-6, 1.0);
  EXPECT_EQ(r.valid_exposures.at<uint8_t>(2), 0);
  EXPECT_NEAR(r.image.at<float>(2), 2.0 / 16e-3, 1.0);  // longest exposure's rounded 1.6 -> 2 DN
  EXPECT_EQ(r.valid_exposures.at<uint8_t>(3), 3);
  EXPECT_NEAR(r.image.at<float>(3), 1e5, 1e5 * 0.01);
  EXPECT_DOUBLE_EQ(r.invalid_fraction, 0.5);
}

// Noisy sensor (1 e-/DN, like the simulator's: 11 % shot noise at 82 DN, the "well exposed" threshold
// of the exposure check) on a scene with large flat regions just above that threshold in the 250 µs
// and in the 2000 µs frame (a dull background under a point light), beside a ramp over every
// exposure's range. The measured exposure ratios must be unbiased. (Choosing the pixels by their own
// short-frame value keeps the flat regions' pixels whose noise happens to be positive: that measured
// 7.4 instead of 8, as the simulated captures did.)
TEST(HdrMerge, ExposureRatioIsUnbiasedOnNoisyData) {
  SensorModel s;
  s.gain_e_per_dn = 1;
  s.read_noise_dn = 2;
  MergeOptions opt;
  opt.sensor = s;
  std::mt19937 rng(5);
  cv::Mat X = radianceRamp(128, 128, 3, 3e3, 3e7);
  X.rowRange(0, 40).setTo(cv::Scalar::all(86.0 / 2000e-6));   // 86 DN at 2000 µs
  X.rowRange(40, 80).setTo(cv::Scalar::all(86.0 / 250e-6));   // 86 DN at 250 µs
  std::vector<cv::Mat> frames;
  for (double e : kExp) frames.push_back(simulate(X, e, s, rng));
  const MergeResult r = mergeBracket(frames, kExp, opt);
  ASSERT_EQ(r.ratio_checks.size(), 2u);
  for (const auto& rc : r.ratio_checks) {
    EXPECT_NEAR(rc.measured / rc.declared, 1.0, 0.01) << "declared " << rc.declared << ", measured " << rc.measured;
    EXPECT_GT(rc.pixels, 1000);
    if (std::getenv("MD_TEST_DEBUG")) std::printf("ratio %g: measured %.4f from %d pixels\n", rc.declared, rc.measured, rc.pixels);
  }
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();

  // The same with a black level and dark current, subtracted through a dark frame.
  std::vector<cv::Mat> darkFrames;
  for (double e : kExp) darkFrames.push_back(simulate(X, e, s, rng, 32, 500));
  const cv::Mat dark = simulate(cv::Mat::zeros(X.size(), X.type()), 16000, s, rng, 32, 500);
  opt.sensor.black_level_dn = 32;  // the dark frame's bias part does not scale with the exposure
  const MergeResult rd = mergeBracket(darkFrames, kExp, opt, dark, 16000);
  ASSERT_EQ(rd.ratio_checks.size(), 2u);
  for (const auto& rc : rd.ratio_checks) {
    EXPECT_NEAR(rc.measured / rc.declared, 1.0, 0.01) << "with a dark frame: declared " << rc.declared << ", measured " << rc.measured;
    EXPECT_GT(rc.pixels, 1000);
    if (std::getenv("MD_TEST_DEBUG")) std::printf("dark frame, ratio %g: measured %.4f from %d pixels\n", rc.declared, rc.measured, rc.pixels);
  }
}

TEST(HdrMerge, AllSaturatedImageIsReported) {
  MergeOptions opt;
  std::vector<cv::Mat> frames{cv::Mat(16, 16, CV_16UC1, cv::Scalar(4095)), cv::Mat(16, 16, CV_16UC1, cv::Scalar(4095))};
  const MergeResult r = mergeBracket(frames, {100, 800}, opt);
  EXPECT_DOUBLE_EQ(r.invalid_fraction, 1.0);
  EXPECT_EQ(r.dynamic_range_db, 0.0);
  ASSERT_FALSE(r.warnings.empty());
  EXPECT_NE(r.warnings.back().find("no valid exposure"), std::string::npos);
}

TEST(HdrMerge, ADarkBracketIsNotWarnedForBeingDark) {
  MergeOptions opt;
  const std::vector<cv::Mat> frames{cv::Mat(16, 16, CV_16UC1, cv::Scalar(0)), cv::Mat(16, 16, CV_16UC1, cv::Scalar(1))};
  EXPECT_FALSE(mergeBracket(frames, {100, 800}, opt).warnings.empty());  // a light condition this dark is wrong
  opt.dark_bracket = true;
  const MergeResult r = mergeBracket(frames, {100, 800}, opt);
  EXPECT_DOUBLE_EQ(r.invalid_fraction, 1.0);  // still reported
  EXPECT_TRUE(r.warnings.empty()) << r.warnings.front();
}

TEST(HdrMerge, WrongDeclaredExposureIsDetected) {
  SensorModel s;
  MergeOptions opt;
  opt.sensor = s;
  opt.condition = "L007";
  std::mt19937 rng(3);
  const cv::Mat X = radianceRamp(64, 64, 1, 1e3, 1.5e7);
  std::vector<cv::Mat> frames;
  for (double e : kExp) frames.push_back(simulate(X, e, s, rng));
  // Declared: the middle exposure is 1000 µs, but the frame was taken at 2000 µs.
  const std::vector<double> declared{250, 1000, 16000};
  const MergeResult r = mergeBracket(frames, declared, opt);
  ASSERT_EQ(r.warnings.size(), 2u);  // both pairs touching the wrong exposure disagree
  EXPECT_NE(r.warnings[0].find("L007"), std::string::npos);
  EXPECT_NE(r.warnings[0].find("declared ratio 4"), std::string::npos) << r.warnings[0];
  EXPECT_NEAR(r.ratio_checks[0].measured, 8.0, 0.2);
  EXPECT_NEAR(r.ratio_checks[1].measured, 8.0, 0.2);
  EXPECT_NEAR(r.ratio_checks[1].declared, 16.0, 1e-9);

  opt.exposure_mismatch_is_error = true;
  try {
    mergeBracket(frames, declared, opt);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "exposures_us");
    EXPECT_NE(e.reason().find("the data give 7.9"), std::string::npos) << e.what();
  }
  // Correct declaration: no warning.
  EXPECT_TRUE(mergeBracket(frames, kExp, opt).warnings.empty());
}

TEST(HdrMerge, DarkFrameIsScaledLinearlyWithExposure) {
  SensorModel s;
  s.black_level_dn = 64;
  s.gain_e_per_dn = 8;
  MergeOptions opt;
  opt.sensor = s;
  std::mt19937 rng(4);
  const double darkCurrent = 4000;  // DN/s: 64 DN extra at 16 ms
  const cv::Mat X = radianceRamp(48, 48, 1, 2e3, 1e5);
  std::vector<cv::Mat> frames;
  for (double e : kExp) frames.push_back(simulate(X, e, s, rng, 64, darkCurrent));
  // A (noise-free, i.e. averaged) dark frame at 8000 µs: 64 + 32 DN.
  const cv::Mat dark = simulate(cv::Mat::zeros(X.size(), CV_32FC1), 8000, s, rng, 64, darkCurrent, false);
  const MergeResult withDark = mergeBracket(frames, kExp, opt, dark, 8000);
  const MergeResult blackOnly = mergeBracket(frames, kExp, opt);
  auto meanRel = [&](const MergeResult& r) {
    double sum = 0;
    int n = 0;
    for (int i = 0; i < int(X.total()); ++i) {
      const double x = X.ptr<float>()[i];
      if (x * 0.016 < 200) continue;
      sum += r.image.ptr<float>()[i] / x - 1.0;
      ++n;
    }
    return sum / n;
  };
  EXPECT_LT(std::abs(meanRel(withDark)), 0.003);
  EXPECT_GT(meanRel(blackOnly), 0.01);  // dark current left in: biased high

  // A bias frame at zero exposure: only the offset, the same at every exposure.
  std::vector<cv::Mat> f2;
  for (double e : kExp) f2.push_back(simulate(X, e, s, rng, 64, 0));
  const cv::Mat bias(X.size(), CV_16UC1, cv::Scalar(64));
  opt.sensor.black_level_dn = 0;  // the bias frame carries the offset
  EXPECT_LT(std::abs(meanRel(mergeBracket(f2, kExp, opt, bias, 0))), 0.003);
  EXPECT_GT(meanRel(mergeBracket(f2, kExp, opt)), 0.01);
}

TEST(HdrMerge, BadInputIsRefusedWithContext) {
  MergeOptions opt;
  const cv::Mat a(8, 8, CV_16UC1, cv::Scalar(100)), b(8, 9, CV_16UC1, cv::Scalar(100));
  EXPECT_THROW(mergeBracket({}, {}, opt), InputError);
  EXPECT_THROW(mergeBracket({a, b}, {100, 200}, opt), InputError);
  EXPECT_THROW(mergeBracket({a, a}, {100}, opt), InputError);
  EXPECT_THROW(mergeBracket({a, a}, {100, -5}, opt), InputError);
  EXPECT_THROW(mergeBracket({a, a}, {100, std::nan("")}, opt), InputError);
  EXPECT_THROW(mergeBracket({cv::Mat(8, 8, CV_8UC1, cv::Scalar(1))}, {100}, opt), InputError);
  // A 16-bit value in a frame declared 12-bit.
  try {
    mergeBracket({cv::Mat(8, 8, CV_16UC1, cv::Scalar(60000))}, {100}, opt);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(e.reason().find("12-bit"), std::string::npos) << e.what();
  }
  EXPECT_THROW(mergeBracket({a}, {100}, opt, cv::Mat(4, 4, CV_16UC1), 100), InputError);
  opt.saturation_fraction = 1.5;
  EXPECT_THROW(mergeBracket({a}, {100}, opt), InputError);
  opt = {};
  opt.sensor.gain_e_per_dn = 0;
  EXPECT_THROW(mergeBracket({a}, {100}, opt), InputError);
}

namespace {
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("md_hdr_" + std::to_string(::getpid()) + "_" + std::to_string(std::rand()));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

Session makeSession(const fs::path& dir, int w, int h) {
  Rig rig;
  rig.camera.width = w;
  rig.camera.height = h;
  rig.lights.resize(2);
  rig.lights[0].position_mm = {10, 0, 30};
  rig.lights[1].position_mm = {-10, 0, 30};
  CapturePlan plan;
  plan.default_exposures_us = kExp;
  LightCondition d{"DARK", ConditionKind::Dark};
  LightCondition a{"ALLON_000", ConditionKind::AllOn};
  LightCondition p0{"L000", ConditionKind::Point, 0};
  LightCondition p1{"L001", ConditionKind::Point, 1};
  p1.time_s = 7.5;
  plan.conditions = {d, a, p0, p1};
  return Session::create(dir / "S", rig, plan);
}
}  // namespace

TEST(HdrMergeSession, MergesFramesResumesAndRecordsInfo) {
  TempDir tmp;
  Session s = makeSession(tmp.path, 32, 24);
  SensorModel sm;
  sm.black_level_dn = 32;
  std::mt19937 rng(5);
  const cv::Mat X = radianceRamp(32, 24, 3, 1e3, 1e6);
  for (double e : kExp) {
    s.writeFrame({"DARK", e, 0.0}, simulate(cv::Mat::zeros(X.size(), CV_32FC3), e, sm, rng, 32, 1000, false));
    s.writeFrame({"ALLON_000", e, 1.0}, simulate(X, e, sm, rng, 32, 1000));
    s.writeFrame({"L000", e, 2.0 + e * 1e-6}, simulate(X * 0.5, e, sm, rng, 32, 1000));
  }
  // L001 has no frames: skipped.
  MergeOptions opt;
  opt.sensor = sm;
  int calls = 0;
  const SessionMergeStats st = mergeSessionWithStats(s, opt, [&](double, const std::string&) { ++calls; });
  EXPECT_EQ(st.merged, 3);
  EXPECT_EQ(st.skipped_no_frames, 1);
  EXPECT_GT(calls, 3);
  ASSERT_TRUE(s.hasHdr("L000"));
  EXPECT_FALSE(s.hasHdr("L001"));
  const HdrInfo info = s.readHdrInfo("L000");
  EXPECT_EQ(info.exposures_us, kExp);
  EXPECT_NEAR(info.time_s, 2.0 + (250 + 2000 + 16000) * 1e-6 / 3, 1e-9);  // from the journal
  EXPECT_GT(info.dynamic_range_db, 40);
  EXPECT_GE(info.invalid_fraction, 0.0);
  // Dark current subtracted: L000 is half of X.
  const cv::Mat l0 = s.readHdr("L000");
  double sum = 0;
  int n = 0;
  for (int i = 0; i < int(X.total()) * 3; ++i)
    if (X.ptr<float>()[i] > 2e4) sum += l0.ptr<float>()[i] / (0.5 * X.ptr<float>()[i]) - 1, ++n;
  EXPECT_LT(std::abs(sum / n), 0.01);
  ASSERT_FALSE(s.history().empty());
  EXPECT_EQ(s.history().back().step, "hdr");
  EXPECT_EQ(s.history().back().parameters["dark_condition"], "DARK");
  for (const auto& w : st.warnings) EXPECT_EQ(w.find("DARK"), std::string::npos) << w;

  // Resumable: a second run merges nothing and keeps the files.
  const auto mtime = fs::last_write_time(s.hdrPath("L000"));
  const SessionMergeStats again = mergeSessionWithStats(s, opt);
  EXPECT_EQ(again.merged, 0);
  EXPECT_EQ(again.skipped_existing, 3);
  EXPECT_EQ(fs::last_write_time(s.hdrPath("L000")), mtime);

  // Removing one HDR image: only that one is merged again.
  fs::remove(s.hdrPath("ALLON_000"));
  EXPECT_EQ(mergeSessionWithStats(s, opt).merged, 1);
}

TEST(HdrMergeSession, CancelStopsBeforeTheNextCondition) {
  TempDir tmp;
  Session s = makeSession(tmp.path, 16, 16);
  std::mt19937 rng(6);
  const cv::Mat X = radianceRamp(16, 16, 1, 1e3, 1e6);
  for (double e : kExp) s.writeFrame({"L000", e, 0.0}, simulate(X, e, SensorModel{}, rng));
  CancelToken cancel;
  cancel.cancel();
  EXPECT_THROW(mergeSession(s, MergeOptions{}, {}, &cancel), Cancelled);
  EXPECT_FALSE(s.hasHdr("L000"));
  mergeSession(s, MergeOptions{});
  EXPECT_TRUE(s.hasHdr("L000"));
}

TEST(HdrMerge, DarkFrameScalingAppliesToEveryChannel) {
  SensorModel s;
  s.black_level_dn = 64;
  s.gain_e_per_dn = 8;
  MergeOptions opt;
  opt.sensor = s;
  std::mt19937 rng(9);
  const cv::Mat X = radianceRamp(32, 32, 3, 2e3, 1e5);
  std::vector<cv::Mat> frames;
  for (double e : kExp) frames.push_back(simulate(X, e, s, rng, 64, 4000));
  const cv::Mat dark = simulate(cv::Mat::zeros(X.size(), CV_32FC3), 8000, s, rng, 64, 4000, false);
  const MergeResult r = mergeBracket(frames, kExp, opt, dark, 8000);
  for (int c = 0; c < 3; ++c) {
    double sum = 0;
    int n = 0;
    for (int i = 0; i < int(X.total()); ++i) {
      const double x = X.ptr<float>()[i * 3 + c];
      if (x * 0.016 < 200) continue;
      sum += r.image.ptr<float>()[i * 3 + c] / x - 1.0, ++n;
    }
    EXPECT_LT(std::abs(sum / n), 0.003) << "channel " << c;
  }
}

// The vectorised merge against the documented per-pixel steps written out plainly (in double), on
// brackets that exercise every branch: saturated, too dark and fallback pixels, unsorted exposures,
// mono and RGB, with and without dark frames, a width that leaves partial chunks and bands.
TEST(HdrMerge, MatchesAPlainPerPixelReference) {
  std::mt19937 rng(11);
  for (int tc = 0; tc < 4; ++tc) {
    const int nch = tc % 2 ? 1 : 3, W = 301 + 17 * tc, H = 37 + 5 * tc;
    const bool withDark = tc >= 2;
    std::vector<double> ex{2000, 250, 16000};  // unsorted on purpose
    SensorModel s;
    s.read_noise_dn = 2.5;
    s.gain_e_per_dn = 0.7;
    s.black_level_dn = 20;
    cv::Mat X(H, W, CV_32FC(nch));
    std::uniform_real_distribution<double> logx(std::log(50.0), std::log(3e7));
    for (size_t i = 0; i < X.total() * size_t(nch); ++i) X.ptr<float>()[i] = float(std::exp(logx(rng)));
    std::vector<cv::Mat> frames, darks;
    for (double e : ex) {
      frames.push_back(simulate(X, e, s, rng, 20));
      if (withDark) {
        cv::Mat d(H, W, CV_32FC(nch));
        cv::randu(d, 15, 25);
        darks.push_back(d);
      }
    }
    MergeOptions o;
    o.sensor = s;
    o.check_exposures = false;
    const MergeResult r = mergeBracketWithDarks(frames, ex, o, darks);
    // The reference, sorted by exposure.
    std::vector<size_t> ord{1, 0, 2};
    const double sat = o.saturation_fraction * s.full_well_dn(), read2 = s.read_noise_dn * s.read_noise_dn;
    int worst = 0;
    double worstRel = 0;
    size_t invalid = 0;
    for (size_t px = 0; px < X.total(); ++px) {
      int minValid = 255;
      for (int c = 0; c < nch; ++c) {
        const size_t i = px * size_t(nch) + size_t(c);
        double x0 = 0, fb = 0;
        int nv = 0;
        for (size_t k = 0; k < 3; ++k) {
          const double t = ex[ord[k]] * 1e-6, rv = frames[ord[k]].ptr<uint16_t>()[i];
          const double sg = rv - (withDark ? darks[ord[k]].ptr<float>()[i] : s.black_level_dn);
          if (rv < sat && sg >= o.min_signal_dn) {
            x0 = sg / t;
            ++nv;
          }
          if (k == 0 || rv < sat) fb = std::max(sg, 0.0) / t;
        }
        double sw = 0, swx = 0;
        for (size_t k = 0; k < 3; ++k) {
          const double t = ex[ord[k]] * 1e-6, rv = frames[ord[k]].ptr<uint16_t>()[i];
          const double sg = rv - (withDark ? darks[ord[k]].ptr<float>()[i] : s.black_level_dn);
          if (!(rv < sat && sg >= o.min_signal_dn)) continue;
          const double w = t * t / (std::max(x0 * t, 0.0) / s.gain_e_per_dn + read2);
          sw += w;
          swx += w * sg / t;
        }
        const double want = nv > 0 ? swx / sw : fb;
        const double got = r.image.ptr<float>()[i];
        const double rel = std::abs(got - want) / std::max(std::abs(want), 1e-3);
        if (rel > worstRel) worstRel = rel, worst = int(i);
        minValid = std::min(minValid, nv);
      }
      ASSERT_EQ(int(r.valid_exposures.ptr<uint8_t>()[px]), minValid) << "case " << tc << ", pixel " << px;
      invalid += minValid == 0;
    }
    EXPECT_LT(worstRel, 2e-6) << "case " << tc << ", element " << worst;
    EXPECT_DOUBLE_EQ(r.invalid_fraction, double(invalid) / double(X.total())) << "case " << tc;
    EXPECT_GT(invalid, 0u) << "case " << tc << ": the bracket should have pixels without a valid exposure";
  }
}
