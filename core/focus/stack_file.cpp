#include "core/focus/stack_file.hpp"

#include <cmath>
#include <sstream>

#include "core/util/error.hpp"

namespace md::focus {

Json StackFile::toJson() const {
  Json doc = extra.is_object() ? extra : Json::object();
  doc["format"] = "microdome-focus-stack";
  doc["version"] = 1;
  doc["step_um"] = step_um;
  doc["depth_of_field_um"] = depth_of_field_um;
  doc["exposure_us"] = exposure_us;
  doc["black_level_dn"] = black_level_dn;
  doc["white_level_dn"] = white_level_dn;
  Json fr = Json::array();
  for (const auto& f : frames) fr.push_back({{"file", f.file}, {"z_um", f.z_um}});
  doc["frames"] = fr;
  if (truth_all_in_focus || truth_focus_z || truth_height) {
    Json t = Json::object();
    if (truth_all_in_focus) t["all_in_focus"] = *truth_all_in_focus;
    if (truth_focus_z) t["focus_z_um"] = *truth_focus_z;
    if (truth_height) t["height_um"] = *truth_height;
    doc["truth"] = t;
  }
  return doc;
}

StackFile StackFile::parse(const Json& doc, const std::string& where) {
  if (!doc.is_object() || doc.value("format", std::string()) != "microdome-focus-stack")
    throw InputError(where, "/format", "is not a focus stack (expected \"format\": \"microdome-focus-stack\")");
  StackFile s;
  auto num = [&](const char* k) { return doc.contains(k) && doc[k].is_number() ? doc[k].get<double>() : 0.0; };
  s.step_um = num("step_um");
  s.depth_of_field_um = num("depth_of_field_um");
  s.exposure_us = num("exposure_us");
  s.black_level_dn = num("black_level_dn");
  s.white_level_dn = num("white_level_dn");
  if (!doc.contains("frames") || !doc["frames"].is_array() || doc["frames"].empty())
    throw InputError(where, "/frames", "the stack lists no frames");
  const Json& fr = doc["frames"];
  for (size_t i = 0; i < fr.size(); ++i) {
    const std::string p = "/frames/" + std::to_string(i);
    if (!fr[i].is_object() || !fr[i].contains("file") || !fr[i]["file"].is_string())
      throw InputError(where, p + "/file", "each frame needs a file name");
    if (!fr[i].contains("z_um") || !fr[i]["z_um"].is_number() || !std::isfinite(fr[i]["z_um"].get<double>()))
      throw InputError(where, p + "/z_um", "each frame needs its stage Z in micrometres");
    StackFrame f{fr[i]["file"].get<std::string>(), fr[i]["z_um"].get<double>()};
    for (size_t j = 0; j < s.frames.size(); ++j)
      if (std::abs(s.frames[j].z_um - f.z_um) < 1e-6) {
        std::ostringstream m;
        m << "repeated Z: frames " << j << " and " << i << " are both at " << f.z_um << " um";
        throw InputError(where, p + "/z_um", m.str());
      }
    s.frames.push_back(f);
  }
  if (doc.contains("truth") && doc["truth"].is_object()) {
    const Json& t = doc["truth"];
    if (t.contains("all_in_focus")) s.truth_all_in_focus = t["all_in_focus"].get<std::string>();
    if (t.contains("focus_z_um")) s.truth_focus_z = t["focus_z_um"].get<std::string>();
    if (t.contains("height_um")) s.truth_height = t["height_um"].get<std::string>();
  }
  s.extra = doc;
  for (const char* k : {"format", "version", "frames", "truth", "step_um", "depth_of_field_um", "exposure_us", "black_level_dn", "white_level_dn"})
    s.extra.erase(k);
  return s;
}

StackFile StackFile::load(const std::filesystem::path& dir) {
  const auto p = dir / kStackFileName;
  if (!std::filesystem::exists(p)) throw InputError(dir.string(), "", "is not a focus stack: it has no stack.json");
  return parse(readJsonFile(p), p.string());
}

void StackFile::save(const std::filesystem::path& dir) const { writeJsonFile(dir / kStackFileName, toJson()); }

}  // namespace md::focus
