#include "core/calibration/hdr_deconvolution.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "core/image/exr_io.hpp"
#include "core/util/error.hpp"

namespace md::calibration {

SessionDeconvolutionStats deconvolveSessionHdr(Session& s, const DeconvolutionOptions& opt, const std::string& psf_source,
                                               const ProgressFn& progress, const CancelToken* cancel) {
  opt.validate();
  const std::string record = opt.toJson().dump();
  SessionDeconvolutionStats st;
  const CapturePlan& plan = s.plan();
  const size_t total = plan.conditions.size();
  size_t idx = 0;
  for (const LightCondition& c : plan.conditions) {
    if (cancel) cancel->check();
    if (progress) progress(double(idx) / double(std::max<size_t>(total, 1)), "deconvolve " + c.id);
    ++idx;
    if (c.kind == ConditionKind::Dark) {
      ++st.skipped_dark;
      continue;
    }
    if (!s.hasHdr(c.id)) {
      ++st.skipped_no_hdr;
      continue;
    }
    const std::filesystem::path p = s.hdrPath(c.id);
    const ExrHeaderInfo h0 = readExrHeader(p);
    if (auto it = h0.strings.find(kExrDeconvolutionAttribute); it != h0.strings.end()) {
      if (it->second == record) {
        ++st.already;
        continue;
      }
      throw InputError(p.string(), kExrDeconvolutionAttribute,
                       "already deconvolved with " + it->second + "; refusing to deconvolve again with " + record +
                           " (remove hdr/ and merge again to change the deconvolution)");
    }
    const cv::Mat image = s.readHdr(c.id);  // in DN/s (the stored scale applied)
    const cv::Mat sharp = deconvolve(image, opt);
    ExrWriteOptions w;
    w.half = true;
    w.scale_to_fit = true;  // as Session::writeHdr: a power-of-two scale when brighter than the half range
    // The image's own attributes (the OpenEXR library writes its standard ones itself); the scale is
    // written again for the new values.
    auto ours = [](const std::string& name) { return name.rfind("microdome.", 0) == 0 && name != kExrScaleAttribute; };
    for (const auto& [k, v] : h0.strings)
      if (ours(k)) w.strings[k] = v;
    for (const auto& [k, v] : h0.numbers)
      if (ours(k)) w.numbers[k] = v;
    w.strings[kExrDeconvolutionAttribute] = record;
    writeExr(p, sharp, w);
    ++st.deconvolved;
  }
  if (progress) progress(1.0, "deconvolution done");
  if (st.deconvolved > 0) {
    Json params = opt.toJson();
    params["psf_file"] = psf_source;
    params["deconvolved"] = st.deconvolved;
    params["already_deconvolved"] = st.already;
    params["skipped_dark"] = st.skipped_dark;
    s.addHistory("deconvolve", params);
  }
  return st;
}

}  // namespace md::calibration
