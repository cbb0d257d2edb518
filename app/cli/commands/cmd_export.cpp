// `microdome export S --format F --out PATH [options]`: a session's maps (OpenEXR, 16-bit PNG/TIFF
// with a JSON sidecar), meshes (PLY, STL, OBJ in um; glTF binary in m), an RTI polynomial texture
// map, a DeepZoom pyramid and an HTML report, for other tools. The options come from
// core/export/options.hpp, the table the studio's Export dialog is built from.
#include <iostream>

#include "command.hpp"
#include "core/export/export.hpp"
#include "core/export/options.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

namespace md::cli {
namespace {

int runExport(const std::vector<std::string>& argv) {
  const Args args(argv, {"quiet"});
  std::vector<std::string> known{"out", "quiet"};
  for (const auto& d : exporting::optionDecls()) known.push_back(d.name);
  args.allowOnly(known);
  if (args.positional().size() != 1) throw UsageError("expected exactly one session folder");
  exporting::ExportOptions o;
  const std::string fmt = args.oneOf("format", exporting::formatNames(), "");
  if (fmt.empty()) throw UsageError("--format is required");
  exporting::setOption(o, "format", fmt);
  const std::string out = args.require("out");
  if (exporting::isMapFormat(o.format) && !args.has("map"))
    throw UsageError("--format " + fmt + " needs --map normals|albedo|height|weights|specular|roughness");
  for (const auto& d : exporting::optionDecls()) {
    if (d.name == "format" || !args.has(d.name)) continue;
    if (!exporting::optionApplies(d, o.format)) {
      std::string fs;
      for (size_t i = 0; i < d.formats.size(); ++i) fs += (i ? ", " : "") + exporting::formatName(d.formats[i]);
      throw UsageError("--" + d.name + " is for --format " + fs);
    }
    try {
      exporting::setOption(o, d.name, args.get(d.name));
    } catch (const InputError& e) {
      throw UsageError(e.what());
    }
  }
  if (args.has("basis") && o.map != exporting::MapKind::Weights) throw UsageError("--basis is for --map weights");
  const Session s = Session::open(args.positional()[0], Session::Mode::ReadOnly);
  ProgressFn progress;
  if (!args.has("quiet") && (o.format == exporting::Format::Ptm || o.format == exporting::Format::Report))
    progress = stderrProgress("export");
  const auto rep = exporting::exportSession(s, out, o, progress, &interruptToken());
  for (const auto& m : rep.messages) std::cerr << "microdome export: " << m << "\n";
  if (exporting::isMeshFormat(o.format))
    std::cout << exporting::formatName(o.format) << " mesh: " << rep.vertices << " vertices, " << rep.triangles
              << " triangles ("
              << (rep.decimate == 1 ? std::string("every pixel") : "one pixel in " + std::to_string(rep.decimate) + " along x and y")
              << "), " << (o.format == exporting::Format::Glb ? "m" : "um") << "\n";
  for (const auto& f : rep.files) std::cout << "wrote " << f.string() << "\n";
  return kOk;
}

std::string usage() {
  return "usage: microdome export SESSION --format F --out PATH [options]\n"
         "  Maps (--format exr|png16|tiff16, with --map):\n"
         "    normals     results/normals.exr, unit vectors in the stage frame\n"
         "    albedo      the fit's diffuse albedo (sum of weights x basis diffuse_rgb), else\n"
         "                results/albedo_ps.exr; linear, the session's colour space\n"
         "    height      results/height_um.exr, um\n"
         "    weights     results/svbrdf/weights_<k>.exr: every basis as PATH_<k>.ext, or only --basis K\n"
         "    specular    sum of weights x specular x fresnel_rgb (RGB)\n"
         "    roughness   GGX alpha fitted to each basis' NDF, mixed by weights x specular\n"
         "    exr: float, with attributes microdome.pixel_pitch_um, microdome.units,\n"
         "    microdome.colour_space, microdome.map, microdome.source. png16/tiff16: 16-bit, with a\n"
         "    sidecar PATH.json naming pitch, units, colour space and the encoding\n"
         "    (value = offset + scale * stored / 65535 per channel).\n"
         "  Meshes of results/height_um.exr at true scale, two triangles per pixel cell:\n"
         "    ply: binary little-endian, um, vertex normals (results/normals.exr) and colours (albedo)\n"
         "    stl: binary, um; beyond STL's 32-bit triangle count the mesh is decimated, with a message\n"
         "    obj: um, with PATH.mtl and the albedo texture PATH.png (the relief in grey without one)\n"
         "    glb: glTF 2.0 binary in metres (Y up), normals, tangents, UVs and a PBR metallic-roughness\n"
         "         material: albedo (baseColor), tangent-space normal map, roughness = sqrt(alpha)\n"
         "  ptm: a PTM_1.2 LRGB polynomial texture map (RTIViewer) fitted to the fit relit under\n"
         "       --ptm-lights directional lights, with PATH.json (lights, exposure)\n"
         "  dzi: a DeepZoom pyramid PATH (.dzi) with tiles in PATH_files/<level>/<col>_<row>.png|jpg\n"
         "  report: an HTML report folder PATH (index.html with albedo, normals, relit, heights with a\n"
         "       colour bar, the fit's figures, the calibration and the history)\n"
         "Options:\n" +
         exporting::optionsHelp() +
         "  --quiet           no progress lines\n"
         "  Exit 3 when the session lacks the result (the message names the step to run),\n"
         "  4 when PATH cannot be written.";
}

const Registrar reg({"export",
                     "export maps (EXR, 16-bit PNG/TIFF), meshes (PLY, STL, OBJ, glTF), a PTM, DeepZoom tiles or an "
                     "HTML report",
                     usage(), runExport});

}  // namespace
}  // namespace md::cli
