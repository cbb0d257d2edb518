#include "core/export/options.hpp"

#include <cmath>
#include <sstream>

#include "core/util/error.hpp"
#include "core/util/translatable.hpp"

namespace md::exporting {

namespace {
using T = OptionDecl::Type;

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

// Everything here is function-local: the CLI builds its help text from the table during static
// initialisation.
const std::vector<OptionDecl>& optionDecls() {
  const std::vector<Format> kMaps{Format::Exr, Format::Png16, Format::Tiff16};
  const std::vector<Format> kMeshes{Format::Ply, Format::Stl, Format::Obj, Format::Glb};
  static const std::vector<OptionDecl> d = {
      {"format", T::Choice, "exr", 0, 0, formatNames(), {}, QT_TRANSLATE_NOOP("md::exporting::OptionDecl", "Format"),
       "exr|png16|tiff16 (a map), ply|stl|obj|glb (a mesh), ptm (RTI), dzi (DeepZoom tiles), report (HTML folder)", true},
      {"map", T::Choice, "height", 0, 0, mapNames(), kMaps, QT_TRANSLATE_NOOP("md::exporting::OptionDecl", "Map"),
       "exr, png16, tiff16: the map, normals, albedo, height, weights, specular or roughness", true},
      {"basis", T::Integer, "-1", -1, 255, {}, {Format::Exr, Format::Png16, Format::Tiff16}, QT_TRANSLATE_NOOP("md::exporting::OptionDecl", "Basis"),
       "--map weights: only basis K (-1: every basis as PATH_<k>.ext)"},
      {"decimate", T::Integer, "1", 1, 4096, {}, kMeshes, QT_TRANSLATE_NOOP("md::exporting::OptionDecl", "Decimation"), "meshes: every Nth pixel in x and y"},
      {"exaggerate", T::Number, "1", 0.01, 1000, {}, kMeshes, QT_TRANSLATE_NOOP("md::exporting::OptionDecl", "Vertical exaggeration"),
       "meshes: heights multiplied by this factor (1 = true scale)"},
      {"image", T::Choice, "albedo", 0, 0, {"albedo", "relit"}, {Format::Dzi}, QT_TRANSLATE_NOOP("md::exporting::OptionDecl", "Image"),
       "dzi: the albedo or the fit relit by the light below"},
      {"tile-size", T::Integer, "254", 8, 4096, {}, {Format::Dzi}, QT_TRANSLATE_NOOP("md::exporting::OptionDecl", "Tile size"), "dzi: tile size in pixels"},
      {"overlap", T::Integer, "1", 0, 64, {}, {Format::Dzi}, QT_TRANSLATE_NOOP("md::exporting::OptionDecl", "Tile overlap"), "dzi: overlap of tiles in pixels"},
      {"tile-format", T::Choice, "png", 0, 0, {"png", "jpg"}, {Format::Dzi}, QT_TRANSLATE_NOOP("md::exporting::OptionDecl", "Tile format"), "dzi: png or jpg tiles"},
      {"light-azimuth", T::Number, "45", -360, 360, {}, {Format::Dzi, Format::Report}, QT_TRANSLATE_NOOP("md::exporting::OptionDecl", "Light azimuth (deg)"),
       "relit images: the directional light's azimuth, degrees from +x toward +y"},
      {"light-elevation", T::Number, "45", 1, 90, {}, {Format::Dzi, Format::Report}, QT_TRANSLATE_NOOP("md::exporting::OptionDecl", "Light elevation (deg)"),
       "relit images: the directional light's elevation above the stage, degrees"},
      {"ptm-lights", T::Integer, "64", 6, 4096, {}, {Format::Ptm}, QT_TRANSLATE_NOOP("md::exporting::OptionDecl", "PTM lights"),
       "ptm: directional lights (elevation >= 10 deg) the fit is rendered under for the polynomial fit"},
  };
  return d;
}

const OptionDecl& optionDecl(const std::string& name) {
  for (const auto& d : optionDecls())
    if (d.name == name) return d;
  throw InputError("", "--" + name, "is not an export option");
}

bool optionApplies(const OptionDecl& d, Format f) {
  if (d.formats.empty()) return true;
  for (auto x : d.formats)
    if (x == f) return true;
  return false;
}

namespace {
double checked(const OptionDecl& d, const std::string& value) {
  const std::string what = "--" + d.name;
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  const bool integer = d.type == T::Integer;
  if (used == 0 || used != value.size() || !std::isfinite(v) || (integer && v != std::floor(v)))
    throw InputError("", what, std::string("expects ") + (integer ? "an integer" : "a number") + " in [" + num(d.min) +
                                   ", " + num(d.max) + "], not '" + value + "'");
  if (v < d.min || v > d.max)
    throw InputError("", what, "expects a value in [" + num(d.min) + ", " + num(d.max) + "], not " + value);
  return v;
}
void checkChoice(const OptionDecl& d, const std::string& value) {
  for (const auto& c : d.choices)
    if (c == value) return;
  std::string list;
  for (size_t i = 0; i < d.choices.size(); ++i) list += (i ? ", " : "") + d.choices[i];
  throw InputError("", "--" + d.name, "expects one of " + list + ", not '" + value + "'");
}
}  // namespace

void setOption(ExportOptions& o, const std::string& name, const std::string& value) {
  const OptionDecl& d = optionDecl(name);
  if (d.type == T::Choice) checkChoice(d, value);
  const double v = d.type == T::Choice ? 0 : checked(d, value);
  if (name == "format") o.format = parseFormat(value);
  else if (name == "map") o.map = parseMapKind(value);
  else if (name == "basis") o.basis = int(v);
  else if (name == "decimate") o.decimate = int(v);
  else if (name == "exaggerate") o.exaggerate = v;
  else if (name == "image") o.image = value;
  else if (name == "tile-size") o.tile_size = int(v);
  else if (name == "overlap") o.overlap = int(v);
  else if (name == "tile-format") o.tile_format = value;
  else if (name == "light-azimuth") o.light_azimuth_deg = v;
  else if (name == "light-elevation") o.light_elevation_deg = v;
  else if (name == "ptm-lights") o.ptm_lights = int(v);
}

std::string optionValue(const ExportOptions& o, const std::string& name) {
  if (name == "format") return formatName(o.format);
  if (name == "map") return mapName(o.map);
  if (name == "basis") return std::to_string(o.basis);
  if (name == "decimate") return std::to_string(o.decimate);
  if (name == "exaggerate") return num(o.exaggerate);
  if (name == "image") return o.image;
  if (name == "tile-size") return std::to_string(o.tile_size);
  if (name == "overlap") return std::to_string(o.overlap);
  if (name == "tile-format") return o.tile_format;
  if (name == "light-azimuth") return num(o.light_azimuth_deg);
  if (name == "light-elevation") return num(o.light_elevation_deg);
  if (name == "ptm-lights") return std::to_string(o.ptm_lights);
  throw InputError("", "--" + name, "is not an export option");
}

void validateOptions(const ExportOptions& o) {
  for (const auto& d : optionDecls()) {
    ExportOptions copy;
    setOption(copy, d.name, optionValue(o, d.name));  // throws when out of limits
  }
  if (o.overlap >= o.tile_size) throw InputError("", "--overlap", "must be smaller than --tile-size");
}

std::string optionsHelp() {
  std::ostringstream s;
  for (const auto& d : optionDecls()) {
    std::string flag = "  --" + d.name + " ";
    if (d.type == T::Choice) {
      for (size_t i = 0; i < d.choices.size(); ++i) flag += (i ? "|" : "") + d.choices[i];
    } else {
      flag += d.type == T::Integer ? "N" : "X";
    }
    s << flag << "\n      " << d.help;
    if (d.required) s << " (required)\n";
    else if (d.type == T::Choice) s << " (default " << d.default_value << ")\n";
    else s << " (default " << d.default_value << "; " << num(d.min) << " to " << num(d.max) << ")\n";
  }
  return s.str();
}

}  // namespace md::exporting
