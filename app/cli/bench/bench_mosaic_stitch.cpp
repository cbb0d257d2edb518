// Stitching a simulated mosaic (docs/mosaic-stitch.md, "Measured"):
//   microdome bench --benchmark_filter=MosaicStitch
//  * BM_MosaicStitch/<fields>/<tile px>: a fields x fields coin mosaic (35 % overlap, 1 um stage error,
//    36 point lights; simulated and its tiles' PS normals computed once, in the temp folder, outside
//    the timing), then `mosaic stitch` timed. Counters: registration mean/max px against the truth,
//    the seam step and its control (um), the stitched heights' rms, each tile's own integration
//    error against the stitched heights over the tile (um).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "core/mosaic/mosaic.hpp"
#include "core/mosaic/simulate_mosaic.hpp"
#include "core/mosaic/stitch.hpp"
#include "core/normals/normals_session.hpp"

namespace {
namespace fs = std::filesystem;

fs::path prepare(int fields, int size) {
  const fs::path dir = fs::temp_directory_path() / ("md-bench-stitch-" + std::to_string(fields) + "x" + std::to_string(size));
  if (fs::exists(dir / "stitch-ready")) return dir;
  fs::remove_all(dir);
  md::mosaic::MosaicSimOptions o;
  o.preset = "coin";
  o.size = size;
  o.fields = fields;
  o.overlap = 0.35;
  o.seed = 5;
  o.stage_error_um = 1.0;
  o.sim.plan.sh_patterns = false;
  o.sim.point_lights = 36;
  md::mosaic::simulateMosaic(dir, o);
  const auto m = md::mosaic::Mosaic::open(dir, md::mosaic::Mosaic::Mode::ReadOnly);
  for (const auto& t : m.tiles()) {
    md::Session s = md::Session::open(m.tileSessionPath(t.id));
    md::normals::SessionNormalsOptions no;
    no.method = md::normals::Method::Ps;
    md::normals::computeSessionNormals(s, no);
  }
  std::FILE* f = std::fopen((dir / "stitch-ready").c_str(), "w");
  if (f) std::fclose(f);
  return dir;
}

void BM_MosaicStitch(benchmark::State& st) {
  const fs::path dir = prepare(int(st.range(0)), int(st.range(1)));
  md::mosaic::StitchReport r;
  md::mosaic::StitchOptions o;
  if (const char* fp = std::getenv("MD_FEATHER_POWER")) o.blend.feather_power = std::atof(fp);
  for (auto _ : st) r = md::mosaic::stitchMosaic(dir, o);
  const auto& a = r.accuracy;
  st.counters["registration_mean_px"] = a.registration_mean_px;
  st.counters["registration_max_px"] = a.registration_max_px;
  st.counters["seam_step_um"] = a.seam_step_rms_um;
  st.counters["control_step_um"] = a.control_step_rms_um;
  st.counters["own_seam_step_um"] = a.own_seam_step_rms_um;
  st.counters["height_rms_um"] = a.height_rms_um;
  st.counters["tile_own_um"] = a.tile_own_rms_um;
  st.counters["stitched_um"] = a.stitched_footprint_rms_um;
  st.counters["pairs"] = r.registration.accepted;
  st.counters["canvas_px"] = double(r.canvas.area());
}
BENCHMARK(BM_MosaicStitch)->Args({2, 96})->Args({3, 128})->Args({4, 128})->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
}  // namespace
