// The fit's report as JSON (results/svbrdf/fit.json): IterationReport and FitReport.
#include "core/svbrdf/fit.hpp"

namespace md::svbrdf {

Json IterationReport::toJson() const {
  return {{"iteration", iteration},
          {"train_rmse", train_rmse},
          {"cv_rmse", cv_rmse},
          {"cv_mae", cv_mae},
          {"heldout_rmse", heldout_rmse},
          {"seconds", seconds},
          {"mean_normal_change_deg", mean_normal_change_deg},
          {"centre_sh_pixels", centre_sh_pixels},
          {"kept", kept}};
}

IterationReport IterationReport::fromJson(const Json& j) {
  IterationReport r;
  r.iteration = j.at("iteration").get<int>();
  r.train_rmse = j.value("train_rmse", 0.0);
  r.cv_rmse = j.at("cv_rmse").get<double>();
  r.cv_mae = j.value("cv_mae", 0.0);
  r.heldout_rmse = j.value("heldout_rmse", 0.0);
  r.seconds = j.value("seconds", 0.0);
  r.mean_normal_change_deg = j.value("mean_normal_change_deg", 0.0);
  r.centre_sh_pixels = j.value("centre_sh_pixels", 0LL);
  r.kept = j.value("kept", true);
  return r;
}

Json FitReport::toJson() const {
  Json j;
  j["K"] = K;
  j["K_requested"] = K_requested == 0 ? Json("auto") : Json(K_requested);
  Json kc = Json::array();
  for (size_t i = 0; i < k_cv.size(); ++i)
    kc.push_back({{"K", k_cv[i].first},
                  {"cv_error", k_cv[i].second},
                  {"start", i < k_split.size() && k_split[i] ? "split of K-1" : "k-means"}});
  j["k_selection"] = kc;
  Json ks = Json::array();
  for (const auto& m : k_small)
    ks.push_back({{"K", m.K},
                  {"share", m.share},
                  {"error_before", m.error_before},
                  {"error_after", m.error_after},
                  {"cv_before", m.cv_before},
                  {"cv_after", m.cv_after},
                  {"accepted", m.accepted}});
  j["k_small_materials"] = ks;
  if (stray_choice.decided)
    j["stray_light_choice"] = stray_choice.resumed
                                  ? Json{{"from", "resumed state"}, {"used", stray_choice.used}}
                                  : Json{{"from", "cross-validation"},
                                         {"cv_without", stray_choice.cv_without},
                                         {"cv_with", stray_choice.cv_with},
                                         {"used", stray_choice.used}};
  Json its = Json::array();
  for (const auto& it : iterations) its.push_back(it.toJson());
  j["iterations"] = its;
  j["heldout_conditions"] = heldout_conditions;
  j["warnings"] = warnings;
  j["normals_init"] = normals_init;
  j["normals_fused"] = normals_fused;
  j["excluded"] = {{"nonfinite", excluded_nonfinite},
                   {"shadow", excluded_shadow},
                   {"cast_shadow", excluded_cast_shadow},
                   {"saturated", excluded_saturated}};
  j["seconds_total"] = seconds_total;
  j["pixel_lights_per_second"] = pixel_lights_per_second;
  j["stopped_because"] = stopped_because;
  return j;
}

}  // namespace md::svbrdf
