// ResultCommit: a step's results staged, recorded in session.json, then moved into place.
#include "core/session/result_commit.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <set>

#include "core/image/exr_io.hpp"
#include "core/util/atomic_file.hpp"
#include "core/util/error.hpp"
#include "core/util/log.hpp"
#include "microdome/version.hpp"

namespace md {
namespace fs = std::filesystem;

namespace {

// A result name must stay inside results/: relative, no "..", not a staging folder.
fs::path checkedName(const Session& s, const std::string& name) {
  const fs::path rel = fs::path(name).lexically_normal();
  const bool bad = name.empty() || rel.is_absolute() || rel.empty() || *rel.begin() == ".." ||
                   rel.begin()->string().rfind(kCommitStagingPrefix, 0) == 0;
  if (bad) throw InputError((s.resultsDir() / name).string(), {}, "a result must be a path inside results/");
  return rel;
}

void fsyncFile(const fs::path& p, bool directory) {
  const int fd = ::open(p.c_str(), (directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY) | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// The files under `dir`, relative to it, leaving out temporaries of atomic writes still in flight.
std::vector<std::string> filesUnder(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (!it->is_regular_file() || isAtomicWriteTemporary(it->path())) continue;
    out.push_back(it->path().lexically_relative(dir).generic_string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Moves every staged file over its place in results/; returns the files that could not be moved.
std::vector<std::string> moveIntoPlace(const fs::path& staging, const fs::path& results, const std::vector<std::string>& files) {
  std::vector<std::string> failed;
  std::set<fs::path> dirs;
  for (const auto& f : files) {
    const fs::path from = staging / f, to = results / f;
    std::error_code ec;
    fs::create_directories(to.parent_path(), ec);
    fs::rename(from, to, ec);
    if (ec) failed.push_back(f + " (" + ec.message() + ")");
    else dirs.insert(to.parent_path());
  }
  for (const auto& d : dirs) fsyncFile(d, true);
  return failed;
}

void removeRetired(const fs::path& results, const Json& removed) {
  if (!removed.is_array()) return;
  for (const auto& r : removed) {
    if (!r.is_string()) continue;
    const fs::path rel = fs::path(r.get<std::string>()).lexically_normal();
    if (rel.empty() || rel.is_absolute() || *rel.begin() == "..") continue;
    std::error_code ec;
    fs::remove(results / rel, ec);
  }
}

std::string newCommitId(const std::string& step) {
  static std::atomic<unsigned> counter{0};
  std::string clean;
  for (char c : step) clean += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  std::string t = utcNowIso();
  t.erase(std::remove_if(t.begin(), t.end(), [](char c) { return c == ':' || c == '-'; }), t.end());
  return clean + "-" + t + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

}  // namespace

std::map<std::string, std::string> resultExrAttributes(const Session& s, std::map<std::string, std::string> attrs) {
  attrs["microdome.program_version"] = kVersion;
  if (!attrs.count("microdome.colour_space")) attrs["microdome.colour_space"] = s.colourSpace();
  if (const auto m = s.colourMatrix(); !m.empty() && !attrs.count("microdome.colour_matrix"))
    attrs["microdome.colour_matrix"] = Json(m).dump();
  return attrs;
}

ResultCommit::ResultCommit(Session& s, std::string step) : s_(s), step_(std::move(step)) {
  s_.requireWritable("write results");
  id_ = newCommitId(step_);
  staging_ = s_.resultsDir() / (std::string(kCommitStagingPrefix) + id_);
  std::error_code ec;
  fs::create_directories(staging_, ec);
  if (ec)
    throw IoError(staging_.string(), {},
                  "cannot make the staging folder for `" + step_ + "`'s results in " + s_.resultsDir().string() + ": " +
                      ec.message() +
                      (ec == std::errc::operation_not_permitted ? " (the folder is immutable, or the file system refuses it)" : ""));
}

ResultCommit::~ResultCommit() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

fs::path ResultCommit::path(const std::string& name) {
  const fs::path p = staging_ / checkedName(s_, name);
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec) throw IoError(p.parent_path().string(), {}, "cannot make the folder: " + ec.message());
  return p;
}

void ResultCommit::writeExr(const std::string& name, const cv::Mat& image, const std::map<std::string, std::string>& attrs,
                            bool half) {
  ExrWriteOptions opt;
  opt.half = half;
  opt.strings = resultExrAttributes(s_, attrs);
  md::writeExr(path(name + ".exr"), image, opt);
}

void ResultCommit::writeJson(const std::string& name, const Json& doc) { writeJsonFile(path(name + ".json"), doc); }

void ResultCommit::remove(const std::string& name) { removed_.push_back(checkedName(s_, name).generic_string()); }

std::vector<std::string> ResultCommit::stagedFiles() const { return filesUnder(staging_); }

void ResultCommit::commit(const Json& parameters) {
  if (committed_) throw IoError(staging_.string(), {}, "the results of `" + step_ + "` were already committed");
  const std::vector<std::string> files = filesUnder(staging_);
  // The staged results are on disk before the entry that records them.
  for (const auto& f : files) fsyncFile(staging_ / f, false);
  fsyncFile(staging_, true);

  const fs::path file = s_.dir_ / "session.json";
  // The lock holder's view: a writer that finished between this session's open and its lock has
  // its history entry on disk; it is kept.
  if (fs::exists(file)) {
    try {
      const Json disk = readJsonFile(file);
      if (disk.contains("history") && disk["history"].is_array()) s_.doc_["history"] = disk["history"];
    } catch (const Error&) {
      // a session.json that cannot be read now is left to the save below, which replaces it
    }
  }
  Json& hist = s_.doc_["history"];
  hist.push_back({{"step", step_},
                  {"time_utc", utcNowIso()},
                  {"program_version", kVersion},
                  {"parameters", parameters.is_object() ? parameters : Json{{"value", parameters}}},
                  {"results", {{"commit", id_}, {"files", files}, {"removed", removed_}}}});
  try {
    s_.save();
  } catch (...) {
    hist.erase(hist.size() - 1);
    throw;
  }
  committed_ = true;  // the commit point: from here on the results are the session's

  const auto failed = moveIntoPlace(staging_, s_.resultsDir(), files);
  removeRetired(s_.resultsDir(), Json(removed_));
  if (!failed.empty()) {
    std::string list;
    for (const auto& f : failed) list += (list.empty() ? "" : ", ") + f;
    throw IoError(staging_.string(), {},
                  "`" + step_ + "` is recorded in session.json but these results could not be moved into results/: " + list +
                      "; the next writing step of this session moves them");
  }
  std::error_code ec;
  fs::remove_all(staging_, ec);
  try {
    s_.journal_.append("step", {{"step", step_}});
  } catch (const Error& e) {
    log::warning("session", std::string("`") + step_ + "` is recorded in session.json, but not in the journal: " + e.what());
  }
}

CommitRecovery recoverResultCommits(const Session& s) {
  CommitRecovery rep;
  const fs::path results = s.resultsDir();
  std::vector<fs::path> stagings;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(results, ec))
    if (e.is_directory() && e.path().filename().string().rfind(kCommitStagingPrefix, 0) == 0) stagings.push_back(e.path());
  if (stagings.empty()) return rep;

  std::map<std::string, Json> recorded;  // commit id -> its "results" record
  try {
    const Json disk = readJsonFile(s.dir() / "session.json");
    if (disk.contains("history") && disk["history"].is_array())
      for (const auto& h : disk["history"])
        if (h.is_object() && h.contains("results") && h["results"].is_object() && h["results"].contains("commit") &&
            h["results"]["commit"].is_string())
          recorded[h["results"]["commit"].get<std::string>()] = h["results"];
  } catch (const Error& e) {
    log::warning("session", std::string("staged results left as they are: session.json cannot be read: ") + e.what());
    return rep;
  }
  for (const auto& dir : stagings) {
    const std::string id = dir.filename().string().substr(std::string(kCommitStagingPrefix).size());
    const auto it = recorded.find(id);
    if (it == recorded.end()) {
      fs::remove_all(dir, ec);
      ++rep.discarded;
      log::info("session", "removed " + dir.string() + ": results of a step that stopped before it was recorded");
      continue;
    }
    const auto failed = moveIntoPlace(dir, results, filesUnder(dir));
    if (!failed.empty()) {
      log::warning("session", "recorded results still in " + dir.string() + ": " + failed.front());
      continue;
    }
    removeRetired(results, it->second.contains("removed") ? it->second["removed"] : Json::array());
    fs::remove_all(dir, ec);
    ++rep.completed;
    log::info("session", "moved the recorded results of commit " + id + " into results/ (the step stopped after recording them)");
  }
  return rep;
}

}  // namespace md
