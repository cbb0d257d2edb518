// The fit's option table (core/svbrdf/fit_options.hpp): the record it writes reads back to the
// same options, a record written by an earlier version still reads, bad records and flags are
// refused naming the member or the flag, every row's limits are FitOptions::validate's, and the
// generated help lists every flag with its default.
#include <gtest/gtest.h>

#include "core/svbrdf/fit.hpp"
#include "core/svbrdf/fit_options.hpp"
#include "core/util/error.hpp"

using md::InputError;
using md::Json;
using namespace md::svbrdf;

namespace {

FitOptions varied() {
  FitOptions o;
  o.K = 3;
  o.stray_light = true;
  o.stray_light_auto = false;
  o.seed = 42;
  o.ndf_per_channel = true;
  o.fresnel_theta_d = true;
  o.k_sweep_paper_model = false;
  o.k_auto_mae = false;
  o.refine_normals = false;
  o.fuse_ps_normals = false;
  o.heldout_fraction = 0.25;
  o.ps_residual_full = 0.01;
  o.normal_prior_residual_deg = 45;
  o.shadow_ratio_horizon_deg = 0;
  o.resume = true;
  return o;
}

std::string thrownBy(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

TEST(FitOptionTable, TheRecordReadsBackToTheSameOptions) {
  FitOptions paper;
  applyPaperSettings(paper);
  for (const FitOptions& o : {FitOptions{}, varied(), paper}) {
    const Json j = fitOptionsToJson(o);
    const FitOptions back = fitOptionsFromJson(j, "fit.json");
    EXPECT_EQ(fitOptionsToJson(back), j);
    EXPECT_EQ(back.K, o.K);
    EXPECT_EQ(back.seed, o.seed);
    EXPECT_EQ(back.refine_normals, o.refine_normals);
    EXPECT_EQ(back.stray_light_auto, o.stray_light_auto);
    EXPECT_DOUBLE_EQ(back.ps_residual_full, o.ps_residual_full);
  }
  // the stray model's parameters are recorded only where the model is on
  EXPECT_FALSE(fitOptionsToJson(FitOptions{}).contains("stray_light"));
  EXPECT_DOUBLE_EQ(fitOptionsToJson(varied())["stray_light"]["zenith"].get<double>(), 0.10);
  EXPECT_FALSE(fitOptionsToJson(FitOptions{}).contains("threads")) << "threads do not shape the result";
}

TEST(FitOptionTable, ARecordOfAnEarlierVersionStillReads) {
  // fit.json's options as the version before the table wrote them (K, seed, the spellings of the
  // choices, the nested k_small and stray_light objects, ps_residual as a pair), less a few members
  // that an older record may lack
  const Json j = Json::parse(R"({"K":3,"basis_sample_pixels":30000,"cast_shadows":true,"cv_folds":10,
    "fresnel":"linear-in-cos-theta-d","heldout_fraction":0.2,"k_auto_metric":"cv_mae","k_max":6,
    "k_small":{"factor":3.0,"gain":0.5,"share":0.002},"k_sweep":"same-as-fit","max_iterations":6,
    "ndf":"per-channel","normal_prior_deg":1.0,"ps_residual":[0.01,0.09],"refine_normals":false,"resume":false,
    "seed":42,"stray_light":{"grazing":0.03,"zenith":0.1},"stray_light_mode":"on","tile_px":128})");
  const FitOptions o = fitOptionsFromJson(j, "fit.json");
  EXPECT_EQ(o.K, 3);
  EXPECT_EQ(o.seed, 42u);
  EXPECT_TRUE(o.fresnel_theta_d);
  EXPECT_TRUE(o.ndf_per_channel);
  EXPECT_FALSE(o.k_sweep_paper_model);
  EXPECT_FALSE(o.refine_normals);
  EXPECT_TRUE(o.stray_light);
  EXPECT_FALSE(o.stray_light_auto);
  EXPECT_DOUBLE_EQ(o.ps_residual_full, 0.01);
  EXPECT_DOUBLE_EQ(o.heldout_fraction, 0.2);
  EXPECT_DOUBLE_EQ(o.normal_prior_residual_deg, FitOptions{}.normal_prior_residual_deg) << "a missing member is its default";
  EXPECT_EQ(fitOptionsFromJson(Json::parse(R"({"K":"auto"})"), "f").K, 0);
}

TEST(FitOptionTable, BadRecordsNameTheMember) {
  auto bad = [](const char* text) { return thrownBy([&] { fitOptionsFromJson(Json::parse(text), "f.json"); }); };
  EXPECT_NE(bad(R"({"K":0})").find("options/K"), std::string::npos);
  EXPECT_NE(bad(R"({"K":"two"})").find("options/K"), std::string::npos);
  EXPECT_NE(bad(R"({"ps_residual":3})").find("options/ps_residual"), std::string::npos);
  EXPECT_NE(bad(R"({"ps_residual":[0.1]})").find("options/ps_residual"), std::string::npos);
  const std::string ndf = bad(R"({"ndf":"foo"})");
  EXPECT_NE(ndf.find("options/ndf"), std::string::npos);
  EXPECT_NE(ndf.find("monochrome, per-channel"), std::string::npos) << ndf;
  EXPECT_NE(bad(R"({"tile_px":2.5})").find("integer"), std::string::npos);
  EXPECT_NE(bad(R"({"cast_shadows":1})").find("true or false"), std::string::npos);
  EXPECT_NE(bad(R"({"k_small":{"share":"x"}})").find("options/k_small/share"), std::string::npos);
  EXPECT_NE(bad(R"({"heldout_fraction":0.5})").find("options/heldout_fraction"), std::string::npos);
  EXPECT_NE(bad(R"([1,2])").find("expected an object"), std::string::npos);
}

TEST(FitOptionTable, FlagsAreCheckedAgainstTheirRows) {
  FitOptions o;
  setFitOptionFromCli(o, "k", "auto");
  EXPECT_EQ(o.K, 0);
  setFitOptionFromCli(o, "k", "4");
  EXPECT_EQ(o.K, 4);
  EXPECT_NE(thrownBy([&] { setFitOptionFromCli(o, "k", "17"); }).find("1..16"), std::string::npos);
  EXPECT_NE(thrownBy([&] { setFitOptionFromCli(o, "k", "2x"); }).find("--k"), std::string::npos);
  const std::string threads = thrownBy([&] { setFitOptionFromCli(o, "threads", "100000"); });
  EXPECT_NE(threads.find("--threads"), std::string::npos);
  EXPECT_NE(threads.find("0..256"), std::string::npos) << threads;
  EXPECT_NE(thrownBy([&] { setFitOptionFromCli(o, "stray-light", "maybe"); }).find("auto or on or off"), std::string::npos);
  EXPECT_NE(thrownBy([&] { setFitOptionFromCli(o, "frobnicate", "1"); }).find("--frobnicate"), std::string::npos);
  setFitOptionFromCli(o, "no-normals", "");
  EXPECT_FALSE(o.refine_normals);
  setFitOptionFromCli(o, "ndf", "rgb");
  EXPECT_TRUE(o.ndf_per_channel);
  setFitOptionFromCli(o, "seed", "7");
  EXPECT_EQ(o.seed, 7u);
  EXPECT_EQ(o.K, 4) << "a flag changes its own option only";
}

TEST(FitOptionTable, EveryRowsLimitsAreThoseOfValidate) {
  for (const auto& d : fitOptionDecls()) {
    if (d.type != FitOptionDecl::Type::Integer && d.type != FitOptionDecl::Type::Number) continue;
    if (d.json == "seed") continue;  // an unsigned 64-bit member: below 0 it cannot be set
    const std::string name = d.cli.empty() ? d.json : "--" + d.cli;
    // the default is within the limits, and a value just beyond either limit fails validate naming it
    EXPECT_NO_THROW(validateFitOptions(FitOptions{})) << name;
    for (double beyond : {d.open_min ? d.min : d.min - 1.0, d.open_max ? d.max : d.max + 1.0}) {
      if (d.max >= 1e300 && beyond > d.min) continue;
      FitOptions o;
      d.set(o, std::to_string(beyond));  // bypasses the row's own check
      if (d.get(o) == d.special) continue;  // K 0 is "auto"
      const std::string e = thrownBy([&] { o.validate(); });
      EXPECT_NE(e.find(name), std::string::npos) << name << " = " << beyond << ": " << e;
    }
  }
}

TEST(FitOptionTable, TheHelpListsEveryFlagWithItsDefault) {
  const std::string help = fitOptionsHelp();
  for (const auto& d : fitOptionDecls()) {
    if (!d.cli.empty()) {
      EXPECT_NE(help.find("--" + d.cli + " "), std::string::npos) << d.cli;
    }
    if (!d.negation.empty()) {
      EXPECT_NE(help.find("--" + d.negation), std::string::npos) << d.negation;
    }
  }
  EXPECT_NE(help.find("(default 6)"), std::string::npos);
  EXPECT_NE(help.find("--stray-light auto|on|off"), std::string::npos);
  for (size_t a = 0, b; (b = help.find('\n', a)) != std::string::npos; a = b + 1) EXPECT_LE(b - a, 100u) << help.substr(a, b - a);
}

}  // namespace
