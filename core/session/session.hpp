#pragma once
// A MicroDome session: a folder holding one capture and everything computed from it.
// The format is documented in docs/session-format.md; this class is its only reader and writer.
//
//   session.json      schema version, sample, rig, capture plan, devices, calibration, history
//   journal.jsonl     append-only progress log (resume after a crash)
//   frames/           raw camera frames, 16-bit PNG: <condition>_<exposure_us>us.png
//   hdr/              one OpenEXR per light condition: <condition>.exr (linear, value per second)
//   calibration/      calibration references and results
//   results/          normals, weights, basis BRDFs, height, renders (EXR/PNG/JSON)
//   ground_truth/     only for simulated sessions: the simulator's truth
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/rig/rig.hpp"
#include "core/session/capture_plan.hpp"
#include "core/session/journal.hpp"
#include "core/util/json_util.hpp"

namespace md {

inline constexpr int kSessionSchemaVersion = 1;

struct HistoryEntry {
  std::string step;             // "simulate", "hdr", "register", "normals", "fit", ...
  std::string time_utc;
  std::string program_version;
  Json parameters = Json::object();
};

// What a frame on disk is: raw counts of the sensor at one exposure of one condition.
struct FrameInfo {
  std::string condition;
  double exposure_us = 0;
  double time_s = 0;  // actual capture time from session start
};

// Attributes stored in each hdr/*.exr (also readable from the file's header).
struct HdrInfo {
  std::string condition;
  std::vector<double> exposures_us;  // the exposures merged
  double time_s = 0;                 // capture time (mean of the bracket)
  double dynamic_range_db = 0;       // 20 log10(max / min valid)
  double invalid_fraction = 0;       // fraction of pixels with no valid exposure
};

struct SessionProblem {
  std::string file;   // path relative to the session folder
  std::string field;  // JSON pointer or "" for whole-file problems
  std::string reason;
};

// An advisory lock on a session for one writing step (docs/session-format.md, ".lock"): flock(2)
// LOCK_EX on SESSION/.lock, which names the holder (pid, step, host, UTC time) while it is held.
// Released when the object is destroyed, and by the kernel when the holding process dies, so the
// lock file of a dead process never blocks. Move-only.
class SessionLock {
public:
  SessionLock() = default;
  SessionLock(SessionLock&& o) noexcept;
  SessionLock& operator=(SessionLock&& o) noexcept;
  SessionLock(const SessionLock&) = delete;
  SessionLock& operator=(const SessionLock&) = delete;
  ~SessionLock();

  // Takes the lock on `dir` for `step` without waiting. A lock held elsewhere (another process,
  // or another lock object in this one) is refused with an IoError naming its holder:
  // "session is being written by `fit` (pid 1234 on host, since 2026-01-01T00:00:00Z)".
  static SessionLock acquire(const std::filesystem::path& dir, const std::string& step);

  bool held() const { return fd_ >= 0; }
  void release();

private:
  int fd_ = -1;
};

class ResultCommit;

class Session {
public:
  enum class Mode { ReadWrite, ReadOnly };

  // Creates a new session folder (and its sub-folders). Refuses a folder that already holds a
  // session.json. `sample` is free-form ({"name": ..., "preset": ...}).
  static Session create(const std::filesystem::path& dir, const Rig& rig, const CapturePlan& plan,
                        const Json& sample = Json::object());

  // Opens and validates session.json (structure, types, schema version, rig, plan). Throws
  // InputError naming file, field and reason; a newer schema version is refused; nothing is rewritten.
  static Session open(const std::filesystem::path& dir, Mode mode = Mode::ReadWrite);

  // Deep check of the files against session.json and the journal: frames and HDR images that the
  // journal records must exist, decode and have the camera's size. Returns every problem found.
  std::vector<SessionProblem> check() const;

  const std::filesystem::path& dir() const { return dir_; }
  Mode mode() const { return mode_; }
  const Rig& rig() const { return rig_; }
  const CapturePlan& plan() const { return plan_; }
  const Json& sample() const { return doc_["sample"]; }
  const Json& devices() const { return doc_["devices"]; }
  const Json& calibration() const { return doc_["calibration"]; }
  // The colour space of the session's images: camera RGB, linear; with a colour calibration applied,
  // also the matrix to linear sRGB (D65). Written into every EXR the session writes
  // ("microdome.colour_space", "microdome.colour_matrix").
  std::string colourSpace() const;
  // The calibrated 3x3 camera-RGB -> linear-sRGB matrix (row-major), or empty without one.
  std::vector<double> colourMatrix() const;
  std::vector<HistoryEntry> history() const;

  // Edits of session.json; each saves atomically.
  void setRig(const Rig& rig);
  void setPlan(const CapturePlan& plan);
  void setDevices(const Json& devices);
  void setCalibration(const Json& calibration);
  void setSample(const Json& sample);
  // Appends a provenance entry (step, parameters, program version, time) and saves.
  void addHistory(const std::string& step, const Json& parameters);

  // ---- frames/ ----
  std::filesystem::path framePath(const std::string& condition, double exposure_us) const;
  // Writes a CV_16UC1 or CV_16UC3 (RGB) frame of the camera's size atomically, then journals it.
  void writeFrame(const FrameInfo& info, const cv::Mat& raw16);
  // Reads a frame; checks it exists, decodes, is 16-bit and has the camera's size.
  cv::Mat readFrame(const std::string& condition, double exposure_us) const;
  bool hasFrame(const std::string& condition, double exposure_us) const;

  // ---- hdr/ ----
  std::filesystem::path hdrPath(const std::string& condition) const;
  // Writes a CV_32FC3 (or C1) linear image of the camera's size with its attributes; journals it.
  void writeHdr(const HdrInfo& info, const cv::Mat& image, bool half = true);
  // Reads an HDR image (or the `roi` part of it); checks size and that the condition is in the plan.
  cv::Mat readHdr(const std::string& condition, std::optional<cv::Rect> roi = std::nullopt) const;
  HdrInfo readHdrInfo(const std::string& condition) const;
  bool hasHdr(const std::string& condition) const;

  // ---- results/, calibration/, ground_truth/ ----
  std::filesystem::path resultsDir() const { return dir_ / "results"; }
  std::filesystem::path calibrationDir() const { return dir_ / "calibration"; }
  std::filesystem::path groundTruthDir() const { return dir_ / "ground_truth"; }
  bool hasGroundTruth() const;
  // Writes `results/<name>.exr` (name may contain sub-folders) atomically.
  void writeResultExr(const std::string& name, const cv::Mat& image,
                      const std::map<std::string, std::string>& attrs = {}, bool half = false);
  cv::Mat readResultExr(const std::string& name) const;
  void writeResultJson(const std::string& name, const Json& doc);
  Json readResultJson(const std::string& name) const;
  bool hasResult(const std::string& fileName) const;  // e.g. "normals.exr"

  // Takes the session lock for a writing step (SessionLock::acquire); refused on a read-only session.
  // Keep the returned object alive for the whole step.
  SessionLock lockForWriting(const std::string& step) const;

  Journal& journal() { return journal_; }
  const Journal& journal() const { return journal_; }

  // The session.json document as last saved (for display and diagnostics).
  const Json& document() const { return doc_; }

private:
  friend class ResultCommit;  // core/session/result_commit.hpp: results and their history entry together
  Session(std::filesystem::path dir, Mode mode);
  void save();
  void requireWritable(const std::string& what) const;
  void checkImageSize(const cv::Mat& m, const std::filesystem::path& file) const;

  std::filesystem::path dir_;
  Mode mode_;
  Json doc_;
  Rig rig_;
  CapturePlan plan_;
  Journal journal_;
};

// Validates a session.json document as Session::open does; throws InputError naming `file`.
void validateSessionDocument(const Json& doc, const std::string& file);

}  // namespace md
