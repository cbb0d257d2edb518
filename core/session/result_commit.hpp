#pragma once
// A step's results and its history entry, committed together (docs/session-format.md, "Results and
// their record"):
//   1. the step writes its results into a staging folder, results/.commit-<id>/, laid out like
//      results/ (path(), writeExr(), writeJson());
//   2. commit() saves session.json with the step's history entry, which names the commit and its
//      files ("results": {"commit": id, "files": [...], "removed": [...]}). That atomic save is the
//      commit point;
//   3. then each staged file is renamed over its place in results/, and the files the step retires
//      (remove()) are deleted.
// A failure before the commit point (a full disk while writing the results or session.json, a
// cancel, any exception) removes the staging folder: the old results and the history stay as they
// were. After it, what a crash left is completed by the next writer: Session::lockForWriting calls
// recoverResultCommits, which moves the files of a commit the history names into place and removes
// a staging folder it does not name. Use it with the session lock held.
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/session/session.hpp"

namespace md {

class ResultCommit {
public:
  // Makes the staging folder in `s`'s results/ for `step` (the history entry's step name).
  ResultCommit(Session& s, std::string step);
  ResultCommit(const ResultCommit&) = delete;
  ResultCommit& operator=(const ResultCommit&) = delete;
  // Not committed: the staging folder and everything in it is removed.
  ~ResultCommit();

  // Where the result `name` (relative to results/, e.g. "height_preview.png", "svbrdf/bases.json")
  // is staged; its folders are made. A writer that takes a path writes there.
  std::filesystem::path path(const std::string& name);
  // As Session::writeResultExr (`name` without ".exr", the same attributes), into the staging folder.
  void writeExr(const std::string& name, const cv::Mat& image, const std::map<std::string, std::string>& attrs = {},
                bool half = false);
  // As Session::writeResultJson, into the staging folder.
  void writeJson(const std::string& name, const Json& doc);
  // results/<name> is deleted when the commit lands (a stale file the step's results replace).
  void remove(const std::string& name);

  // Records the history entry (step, `parameters`, the commit) in session.json, then moves the
  // staged files into place. Throws IoError when session.json cannot be saved (nothing changed) or,
  // after the commit point, when a file cannot be moved (recorded; the next writer completes it).
  void commit(const Json& parameters);

  const std::string& id() const { return id_; }
  const std::filesystem::path& stagingDir() const { return staging_; }
  // The results staged so far, relative to results/.
  std::vector<std::string> stagedFiles() const;

private:
  Session& s_;
  std::string step_;
  std::string id_;
  std::filesystem::path staging_;
  std::vector<std::string> removed_;
  bool committed_ = false;
};

struct CommitRecovery {
  int completed = 0;  // commits the history names, their files moved into place
  int discarded = 0;  // staging folders of steps that never reached their commit point
};

// Completes or discards what interrupted commits left in `s`'s results/ (see above), reading the
// history from session.json on disk. Call it with the session lock held (lockForWriting does).
CommitRecovery recoverResultCommits(const Session& s);

// The attributes every result EXR of `s` carries (program version, colour space and matrix), added
// to `attrs` where it does not set them.
std::map<std::string, std::string> resultExrAttributes(const Session& s, std::map<std::string, std::string> attrs);

// The prefix of a staging folder's name in results/.
inline constexpr const char* kCommitStagingPrefix = ".commit-";

}  // namespace md
