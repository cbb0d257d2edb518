// `microdome export S --format F --out PATH [--map M] [--basis K] [--decimate N]`: a session's maps
// (OpenEXR, 16-bit PNG/TIFF with a JSON sidecar) and meshes in um (PLY, STL, OBJ) for other tools.
#include <iostream>

#include "command.hpp"
#include "core/export/export.hpp"
#include "core/session/session.hpp"
#include "core/util/error.hpp"

namespace md::cli {
namespace {

int runExport(const std::vector<std::string>& argv) {
  const Args args(argv, {});
  args.allowOnly({"format", "out", "map", "basis", "decimate"});
  if (args.positional().size() != 1) throw UsageError("expected exactly one session folder");
  exporting::ExportOptions o;
  o.format = exporting::parseFormat(args.oneOf("format", {"exr", "png16", "tiff16", "ply", "stl", "obj"}, ""));
  const std::string out = args.require("out");
  if (exporting::isMeshFormat(o.format)) {
    if (args.has("map")) throw UsageError("--map is for the map formats (exr, png16, tiff16)");
  } else {
    if (!args.has("map")) throw UsageError("--format " + exporting::formatName(o.format) + " needs --map normals|albedo|height|weights");
    o.map = exporting::parseMapKind(args.oneOf("map", {"normals", "albedo", "height", "weights"}, ""));
    if (args.has("decimate")) throw UsageError("--decimate is for the mesh formats (ply, stl, obj)");
  }
  if (args.has("basis") && !(o.map == exporting::MapKind::Weights && !exporting::isMeshFormat(o.format)))
    throw UsageError("--basis is for --map weights");
  o.basis = int(args.integer("basis", -1));
  if (args.has("basis") && o.basis < 0) throw UsageError("--basis expects an integer >= 0");
  o.decimate = int(args.integer("decimate", 1));
  if (o.decimate < 1) throw UsageError("--decimate expects an integer >= 1");
  const Session s = Session::open(args.positional()[0], Session::Mode::ReadOnly);
  const auto rep = exporting::exportSession(s, out, o);
  for (const auto& m : rep.messages) std::cerr << "microdome export: " << m << "\n";
  if (exporting::isMeshFormat(o.format))
    std::cout << exporting::formatName(o.format) << " mesh: " << rep.vertices << " vertices, " << rep.triangles
              << " triangles ("
              << (rep.decimate == 1 ? std::string("every pixel") : "one pixel in " + std::to_string(rep.decimate) + " along x and y")
              << "), um\n";
  for (const auto& f : rep.files) std::cout << "wrote " << f.string() << "\n";
  return kOk;
}

const Registrar reg({"export", "export a session's maps (EXR, 16-bit PNG/TIFF) or its surface as a mesh (PLY, STL, OBJ)",
                     "usage: microdome export SESSION --format F --out PATH [options]\n"
                     "  Maps (--format exr|png16|tiff16, with --map):\n"
                     "    --map normals     results/normals.exr, unit vectors in the stage frame\n"
                     "    --map albedo      the fit's diffuse albedo (sum of weights x basis diffuse_rgb), else\n"
                     "                      results/albedo_ps.exr; linear, the session's colour space\n"
                     "    --map height      results/height_um.exr, um\n"
                     "    --map weights     results/svbrdf/weights_<k>.exr: every basis as PATH_<k>.ext, or\n"
                     "    --basis K         only basis K, as PATH\n"
                     "    exr: float, with attributes microdome.pixel_pitch_um, microdome.units,\n"
                     "    microdome.colour_space, microdome.map, microdome.source. png16/tiff16: 16-bit, with a\n"
                     "    sidecar PATH.json naming pitch, units, colour space and the encoding\n"
                     "    (value = offset + scale * stored / 65535 per channel).\n"
                     "  Meshes (--format ply|stl|obj) of results/height_um.exr at true scale, in um (x, y in the\n"
                     "  stage frame at the pixel pitch, z the height), two triangles per pixel cell:\n"
                     "    ply: binary little-endian, vertex normals (results/normals.exr) and colours (albedo)\n"
                     "    stl: binary; beyond STL's 32-bit triangle count the mesh is decimated, with a message\n"
                     "    obj: with PATH.mtl and the albedo texture PATH.png (the relief in grey without one)\n"
                     "    --decimate N      every Nth pixel in x and y (default 1)\n"
                     "  Exit 3 when the session lacks the result (the message names the step to run),\n"
                     "  4 when PATH cannot be written.",
                     runExport});

}  // namespace
}  // namespace md::cli
