#pragma once
// The optional deconvolution step of a session's HDR images (`microdome hdr --deconvolve PSF.json`):
// every hdr/ image but the dark condition's is deconvolved in place with the measured PSF
// (docs/calibration.md). Each image records the deconvolution in its attribute
// "microdome.deconvolution" (the options as JSON), so the step is resumable and never applied twice.
#include <string>

#include "core/calibration/deconvolution.hpp"
#include "core/session/session.hpp"
#include "core/util/progress.hpp"

namespace md::calibration {

inline constexpr const char* kExrDeconvolutionAttribute = "microdome.deconvolution";

struct SessionDeconvolutionStats {
  int deconvolved = 0;       // images deconvolved by this call
  int already = 0;           // images that carried the same deconvolution already (skipped)
  int skipped_dark = 0;      // dark conditions, left as they are
  int skipped_no_hdr = 0;    // conditions without an HDR image
};

// Deconvolves the session's HDR images in plan order with `opt`; `psf_source` (the PSF file) is
// recorded in the history entry "deconvolve" (written when at least one image was deconvolved).
// An image that already carries a different deconvolution is an md::InputError naming it: merge
// again (remove hdr/ and run `microdome hdr`) to deconvolve with other settings. Polls `cancel`
// between images (each write is atomic, so an interrupted step leaves complete images).
SessionDeconvolutionStats deconvolveSessionHdr(Session& s, const DeconvolutionOptions& opt, const std::string& psf_source,
                                               const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

}  // namespace md::calibration
