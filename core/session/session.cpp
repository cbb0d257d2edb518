#include "core/session/session.hpp"

#include <unistd.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/image/exr_io.hpp"
#include "core/image/image_io.hpp"
#include "core/session/result_commit.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "microdome/version.hpp"

namespace md {
namespace fs = std::filesystem;

namespace {
const char* kSubdirs[] = {"frames", "hdr", "calibration", "results"};

std::string exposureTag(double exposure_us) {
  std::ostringstream s;
  s.precision(10);
  s << exposure_us;
  return s.str();
}

Json emptyDoc() {
  return Json{{"schema_version", kSessionSchemaVersion},
              {"created_utc", utcNowIso()},
              {"program", {{"name", kProgramName}, {"version", kVersion}}},
              {"sample", Json::object()},
              {"devices", Json::object()},
              {"calibration", Json::object()},
              {"history", Json::array()}};
}
}  // namespace

void validateSessionDocument(const Json& doc, const std::string& file) {
  const JsonRef root(doc, file);
  root.requireObject();
  const JsonRef ver = root["schema_version"];
  const long long v = ver.integer();
  if (v > kSessionSchemaVersion)
    ver.fail("schema version " + std::to_string(v) + " was written by a newer MicroDome; this version (" +
             kVersion + ") reads up to version " + std::to_string(kSessionSchemaVersion) + ". Upgrade MicroDome to open it");
  if (v < 1) ver.fail("unknown schema version " + std::to_string(v));
  root["sample"].requireObject();
  const Rig rig = Rig::fromJson(root["rig"]);
  CapturePlan::fromJson(root["capture_plan"], rig.lights.size());
  if (root.has("devices")) root["devices"].requireObject();
  if (root.has("calibration")) {
    const JsonRef cal = root["calibration"];
    cal.requireObject();
    // The colour matrix every EXR of the session names (colourMatrix): 3 rows of 3 numbers.
    if (cal.has("color") && cal["color"].has("matrix")) {
      const JsonRef m = cal["color"]["matrix"];
      m.requireArray();
      if (m.size() != 3) m.fail("expected 3 rows, found " + std::to_string(m.size()));
      for (size_t r = 0; r < 3; ++r) m[r].vec3();
    }
  }
  const JsonRef hist = root["history"];
  hist.requireArray();
  for (size_t i = 0; i < hist.size(); ++i) {
    hist[i]["step"].str();
    hist[i]["time_utc"].str();
    hist[i]["program_version"].str();
    hist[i]["parameters"].requireObject();
    if (hist[i].has("results")) {  // a step committed with its results (result_commit.hpp)
      const JsonRef r = hist[i]["results"];
      r["commit"].str();
      r["files"].requireArray();
      for (size_t k = 0; k < r["files"].size(); ++k) r["files"][k].str();
      if (r.has("removed"))
        for (size_t k = 0; k < r["removed"].size(); ++k) r["removed"][k].str();
    }
  }
}

Session::Session(fs::path dir, Mode mode) : dir_(std::move(dir)), mode_(mode), journal_(dir_ / "journal.jsonl") {}

Session Session::create(const fs::path& dir, const Rig& rig, const CapturePlan& plan, const Json& sample) {
  if (fs::exists(dir / "session.json"))
    throw InputError((dir / "session.json").string(), {}, "a session already exists here; refusing to overwrite it");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError(dir.string(), {}, "cannot create session folder: " + ec.message());
  for (const char* sub : kSubdirs) {
    fs::create_directories(dir / sub, ec);
    if (ec) throw IoError((dir / sub).string(), {}, "cannot create folder: " + ec.message());
  }
  Session s(dir, Mode::ReadWrite);
  s.doc_ = emptyDoc();
  s.doc_["sample"] = sample.is_object() ? sample : Json::object();
  s.doc_["rig"] = rig.toJson();
  s.doc_["capture_plan"] = plan.toJson();
  validateSessionDocument(s.doc_, (dir / "session.json").string());
  s.rig_ = rig;
  s.plan_ = plan;
  s.save();
  s.journal_.append("created", {{"program_version", kVersion}});
  return s;
}

Session Session::open(const fs::path& dir, Mode mode) {
  const fs::path file = dir / "session.json";
  if (!fs::is_directory(dir)) throw IoError(dir.string(), {}, "not a folder");
  if (!fs::exists(file)) throw IoError(file.string(), {}, "no session.json: this folder is not a MicroDome session");
  Session s(dir, mode);
  s.doc_ = readJsonFile(file);
  validateSessionDocument(s.doc_, file.string());
  const JsonRef root(s.doc_, file.string());
  s.rig_ = Rig::fromJson(root["rig"]);
  s.plan_ = CapturePlan::fromJson(root["capture_plan"], s.rig_.lights.size());
  if (!s.doc_.contains("devices")) s.doc_["devices"] = Json::object();
  if (!s.doc_.contains("calibration")) s.doc_["calibration"] = Json::object();
  s.journal_.entries();  // a corrupt journal (not just a torn last line) is an error at open time
  if (mode == Mode::ReadWrite && ::access(dir.c_str(), W_OK) != 0)
    throw IoError(dir.string(), {}, "session folder is read-only; open it read-only to inspect it");
  return s;
}

void Session::requireWritable(const std::string& what) const {
  if (mode_ == Mode::ReadOnly) throw IoError(dir_.string(), {}, "session opened read-only: cannot " + what);
}

void Session::save() {
  requireWritable("save session.json");
  validateSessionDocument(doc_, (dir_ / "session.json").string());
  writeJsonFile(dir_ / "session.json", doc_);
}

std::vector<HistoryEntry> Session::history() const {
  std::vector<HistoryEntry> out;
  for (const auto& h : doc_["history"])
    out.push_back({h["step"], h["time_utc"], h["program_version"], h["parameters"]});
  return out;
}

void Session::setRig(const Rig& rig) {
  requireWritable("change the rig");
  Json backup = doc_["rig"];
  doc_["rig"] = rig.toJson();
  try {
    save();
  } catch (...) {
    doc_["rig"] = backup;
    throw;
  }
  rig_ = rig;
}

void Session::setPlan(const CapturePlan& plan) {
  requireWritable("change the capture plan");
  Json backup = doc_["capture_plan"];
  doc_["capture_plan"] = plan.toJson();
  try {
    save();
  } catch (...) {
    doc_["capture_plan"] = backup;
    throw;
  }
  plan_ = plan;
}

namespace {
template <class F>
void transact(Json& doc, const char* key, const Json& value, F&& saveFn) {
  Json backup = doc[key];
  doc[key] = value;
  try {
    saveFn();
  } catch (...) {
    doc[key] = backup;
    throw;
  }
}
}  // namespace

void Session::setDevices(const Json& devices) { transact(doc_, "devices", devices, [&] { save(); }); }
void Session::setCalibration(const Json& calibration) { transact(doc_, "calibration", calibration, [&] { save(); }); }
void Session::setSample(const Json& sample) { transact(doc_, "sample", sample, [&] { save(); }); }

void Session::addHistory(const std::string& step, const Json& parameters) {
  requireWritable("record history");
  doc_["history"].push_back({{"step", step},
                             {"time_utc", utcNowIso()},
                             {"program_version", kVersion},
                             {"parameters", parameters.is_object() ? parameters : Json{{"value", parameters}}}});
  try {
    save();
  } catch (...) {
    doc_["history"].erase(doc_["history"].size() - 1);
    throw;
  }
  journal_.append("step", {{"step", step}});
}

void Session::checkImageSize(const cv::Mat& m, const fs::path& file) const {
  if (m.cols != rig_.camera.width || m.rows != rig_.camera.height)
    throw InputError(file.string(), {},
                     "image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) + " but the camera is " +
                         std::to_string(rig_.camera.width) + "x" + std::to_string(rig_.camera.height));
}

fs::path Session::framePath(const std::string& condition, double exposure_us) const {
  return dir_ / "frames" / (condition + "_" + exposureTag(exposure_us) + "us.png");
}

void Session::writeFrame(const FrameInfo& info, const cv::Mat& raw16) {
  requireWritable("write frames");
  if (!plan_.find(info.condition))
    throw InputError(dir_.string(), "capture_plan", "no condition \"" + info.condition + "\" in the plan");
  const fs::path p = framePath(info.condition, info.exposure_us);
  if (raw16.depth() != CV_16U || (raw16.channels() != 1 && raw16.channels() != 3))
    throw InputError(p.string(), {}, "a frame must be a 16-bit mono or RGB image");
  checkImageSize(raw16, p);
  writePng16(p, raw16);
  journal_.append("frame", {{"condition", info.condition},
                            {"exposure_us", info.exposure_us},
                            {"time_s", info.time_s},
                            {"file", fs::relative(p, dir_).string()}});
}

bool Session::hasFrame(const std::string& condition, double exposure_us) const {
  return fs::exists(framePath(condition, exposure_us));
}

cv::Mat Session::readFrame(const std::string& condition, double exposure_us) const {
  const fs::path p = framePath(condition, exposure_us);
  if (!fs::exists(p)) throw IoError(p.string(), {}, "frame missing");
  cv::Mat m = readImageAnyDepth(p);
  if (m.depth() != CV_16U) throw InputError(p.string(), {}, "frame is not 16-bit");
  checkImageSize(m, p);
  return m;
}

fs::path Session::hdrPath(const std::string& condition) const { return dir_ / "hdr" / (condition + ".exr"); }

void Session::writeHdr(const HdrInfo& info, const cv::Mat& image, bool half) {
  requireWritable("write HDR images");
  const LightCondition* c = plan_.find(info.condition);
  if (!c) throw InputError(dir_.string(), "capture_plan", "no condition \"" + info.condition + "\" in the plan");
  const fs::path p = hdrPath(info.condition);
  checkImageSize(image, p);
  ExrWriteOptions opt;
  opt.half = half;
  opt.scale_to_fit = half;  // bright short exposures reach ~1e7 DN/s: stored with a power-of-two scale
  opt.strings["microdome.condition"] = info.condition;
  opt.strings["microdome.kind"] = conditionKindName(c->kind);
  if (c->kind == ConditionKind::Point) opt.numbers["microdome.led"] = c->led;
  if (!c->pattern.empty()) opt.strings["microdome.pattern"] = c->pattern;
  opt.strings["microdome.exposures_us"] = Json(info.exposures_us).dump();
  opt.numbers["microdome.time_s"] = info.time_s;
  opt.numbers["microdome.dynamic_range_db"] = info.dynamic_range_db;
  opt.numbers["microdome.invalid_fraction"] = info.invalid_fraction;
  opt.strings["microdome.units"] = "linear, per second of exposure";
  opt.strings["microdome.colour_space"] = colourSpace();
  if (const auto m = colourMatrix(); !m.empty()) opt.strings["microdome.colour_matrix"] = Json(m).dump();
  writeExr(p, image, opt);
  journal_.append("hdr", {{"condition", info.condition}, {"file", fs::relative(p, dir_).string()}});
}

bool Session::hasHdr(const std::string& condition) const { return fs::exists(hdrPath(condition)); }

cv::Mat Session::readHdr(const std::string& condition, std::optional<cv::Rect> roi) const {
  if (!plan_.find(condition))
    throw InputError(dir_.string(), "capture_plan", "no condition \"" + condition + "\" in the plan");
  const fs::path p = hdrPath(condition);
  if (!fs::exists(p)) throw IoError(p.string(), {}, "HDR image missing");
  auto checkSize = [&](const ExrHeaderInfo& h) {
    if (h.width != rig_.camera.width || h.height != rig_.camera.height)
      throw InputError(p.string(), {},
                       "image is " + std::to_string(h.width) + "x" + std::to_string(h.height) + " but the camera is " +
                           std::to_string(rig_.camera.width) + "x" + std::to_string(rig_.camera.height));
  };
  ExrHeaderInfo h;
  cv::Mat m;
  try {
    m = readExr(p, roi, &h);
  } catch (const InputError&) {
    // A region outside an image of the wrong size: the size is the error to name.
    if (roi) checkSize(readExrHeader(p));
    throw;
  }
  checkSize(h);
  return m;
}

HdrInfo Session::readHdrInfo(const std::string& condition) const {
  const fs::path p = hdrPath(condition);
  const ExrHeaderInfo h = readExrHeader(p);
  HdrInfo info;
  info.condition = condition;
  auto s = h.strings.find("microdome.exposures_us");
  if (s != h.strings.end()) {
    try {
      info.exposures_us = Json::parse(s->second).get<std::vector<double>>();
    } catch (const std::exception&) {
      throw InputError(p.string(), "microdome.exposures_us", "attribute is not a JSON list of numbers");
    }
  }
  auto num = [&](const char* k) {
    auto it = h.numbers.find(k);
    return it == h.numbers.end() ? 0.0 : it->second;
  };
  info.time_s = num("microdome.time_s");
  info.dynamic_range_db = num("microdome.dynamic_range_db");
  info.invalid_fraction = num("microdome.invalid_fraction");
  return info;
}

bool Session::hasGroundTruth() const { return fs::is_directory(groundTruthDir()); }

void Session::writeResultExr(const std::string& name, const cv::Mat& image,
                             const std::map<std::string, std::string>& attrs, bool half) {
  requireWritable("write results");
  const fs::path p = resultsDir() / (name + ".exr");
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  ExrWriteOptions opt;
  opt.half = half;
  opt.strings = resultExrAttributes(*this, attrs);
  writeExr(p, image, opt);
}

std::vector<double> Session::colourMatrix() const {
  const Json& c = doc_["calibration"];
  if (!c.is_object() || !c.contains("color") || !c["color"].contains("matrix")) return {};
  std::vector<double> m;
  for (const auto& row : c["color"]["matrix"])
    for (const auto& v : row) m.push_back(v.get<double>());
  return m.size() == 9 ? m : std::vector<double>{};
}

std::string Session::colourSpace() const {
  return colourMatrix().empty() ? "camera RGB, linear (no colour calibration)"
                                : "camera RGB, linear; microdome.colour_matrix (row-major) takes it to linear sRGB (D65)";
}

cv::Mat Session::readResultExr(const std::string& name) const {
  const fs::path p = resultsDir() / (name + ".exr");
  if (!fs::exists(p)) throw IoError(p.string(), {}, "result missing");
  return readExr(p);
}

void Session::writeResultJson(const std::string& name, const Json& doc) {
  requireWritable("write results");
  const fs::path p = resultsDir() / (name + ".json");
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  writeJsonFile(p, doc);
}

Json Session::readResultJson(const std::string& name) const { return readJsonFile(resultsDir() / (name + ".json")); }

bool Session::hasResult(const std::string& fileName) const { return fs::exists(resultsDir() / fileName); }

std::vector<SessionProblem> Session::check() const {
  std::vector<SessionProblem> out;
  auto rel = [&](const fs::path& p) { return fs::relative(p, dir_).string(); };
  bool torn = false;
  std::vector<Json> entries;
  try {
    entries = journal_.entries(&torn);
  } catch (const Error& e) {
    out.push_back({"journal.jsonl", {}, e.reason()});
  }
  if (torn) out.push_back({"journal.jsonl", {}, "last entry incomplete (interrupted write); ignored"});
  // Every session's journal starts with its "created" entry; without it nothing written can be checked.
  if (!fs::exists(dir_ / "journal.jsonl"))
    out.push_back({"journal.jsonl", {}, "missing: the record of the frames and HDR images written is lost, so none can be checked"});
  for (const auto& e : entries) {
    const std::string ev = e.value("event", "");
    if (ev == "frame") {
      const fs::path p = framePath(e.value("condition", ""), e.value("exposure_us", 0.0));
      if (!fs::exists(p)) {
        out.push_back({rel(p), {}, "the journal records this frame but the file is missing"});
        continue;
      }
      try {
        readFrame(e.value("condition", ""), e.value("exposure_us", 0.0));
      } catch (const Error& err) {
        out.push_back({rel(p), {}, err.reason()});
      }
    } else if (ev == "hdr") {
      const std::string c = e.value("condition", "");
      const fs::path p = hdrPath(c);
      if (!fs::exists(p)) {
        out.push_back({rel(p), {}, "the journal records this HDR image but the file is missing"});
        continue;
      }
      try {
        readHdr(c);
      } catch (const Error& err) {
        out.push_back({rel(p), {}, err.reason()});
      }
    }
  }
  // Left-over temporary files from interrupted atomic writes: reported, never silently removed.
  for (const char* sub : kSubdirs) {
    std::error_code ec;
    for (const auto& f : fs::directory_iterator(dir_ / sub, ec))
      if (isAtomicWriteTemporary(f.path()))
        out.push_back({rel(f.path()), {}, "temporary file left by an interrupted write (safe to delete)"});
  }
  // A step stopped while committing its results (result_commit.hpp): the next writer finishes it.
  {
    std::error_code ec;
    for (const auto& f : fs::directory_iterator(resultsDir(), ec))
      if (f.is_directory() && f.path().filename().string().rfind(kCommitStagingPrefix, 0) == 0)
        out.push_back({rel(f.path()), {},
                       "results of a step that stopped while committing them; the next writing step moves them into "
                       "place if the history records them, else removes them"});
  }
  return out;
}

}  // namespace md
