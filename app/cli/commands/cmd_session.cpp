// `microdome session info|check|history S`: inspect a session folder.
#include <iostream>

#include "command.hpp"
#include "core/session/session.hpp"

namespace md::cli {
namespace {

Session openArg(const Args& a) {
  if (a.positional().size() != 1) throw UsageError("expected exactly one session folder");
  return Session::open(a.positional()[0], Session::Mode::ReadOnly);
}

int runInfo(const std::vector<std::string>& argv) {
  const Args a(argv, {"json"});
  a.allowOnly({"json"});
  const Session s = openArg(a);
  size_t counts[4] = {0, 0, 0, 0};
  size_t hdr = 0;
  for (const auto& c : s.plan().conditions) {
    counts[static_cast<int>(c.kind)]++;
    if (s.hasHdr(c.id)) ++hdr;
  }
  Json j{{"session", s.dir().string()},
         {"schema_version", s.document()["schema_version"]},
         {"sample", s.sample()},
         {"rig", {{"name", s.rig().name}, {"lights", s.rig().lights.size()},
                  {"camera", {{"width", s.rig().camera.width}, {"height", s.rig().camera.height},
                              {"pixel_pitch_um", s.rig().camera.pixel_pitch_um}}}}},
         {"conditions", {{"point", counts[0]}, {"pattern", counts[1]}, {"all_on", counts[2]}, {"dark", counts[3]}}},
         {"hdr_images", hdr},
         {"history_steps", s.history().size()},
         {"ground_truth", s.hasGroundTruth()}};
  if (a.has("json")) {
    std::cout << j.dump(2) << "\n";
    return kOk;
  }
  std::cout << "session       " << s.dir().string() << "\n"
            << "sample        " << s.sample().dump() << "\n"
            << "rig           " << s.rig().name << ", " << s.rig().lights.size() << " lights, camera "
            << s.rig().camera.width << "x" << s.rig().camera.height << " at " << s.rig().camera.pixel_pitch_um
            << " um/px\n"
            << "conditions    " << counts[0] << " point, " << counts[1] << " pattern, " << counts[2] << " all-on, "
            << counts[3] << " dark\n"
            << "hdr images    " << hdr << " of " << s.plan().conditions.size() << "\n"
            << "history       " << s.history().size() << " steps\n"
            << "ground truth  " << (s.hasGroundTruth() ? "yes" : "no") << "\n";
  return kOk;
}

int runCheck(const std::vector<std::string>& argv) {
  const Args a(argv, {"json", "complete"});
  a.allowOnly({"json", "complete"});
  const Session s = openArg(a);  // structural validation happens here (throws with file/field/reason)
  const auto problems = s.check();
  // A capture or simulation that stopped part way is consistent (resumable) but incomplete: the
  // plan's conditions without an HDR image are counted, and the first of them named.
  size_t hdr = 0;
  std::string firstMissing;
  for (const auto& c : s.plan().conditions) {
    if (s.hasHdr(c.id)) ++hdr;
    else if (firstMissing.empty()) firstMissing = c.id;
  }
  const size_t total = s.plan().conditions.size();
  const bool complete = hdr == total;
  if (a.has("json")) {
    Json arr = Json::array();
    for (const auto& p : problems) arr.push_back({{"file", p.file}, {"field", p.field}, {"reason", p.reason}});
    Json out{{"session", s.dir().string()}, {"problems", arr}, {"complete", complete}, {"hdr_images", hdr}, {"conditions", total}};
    if (!complete) out["first_missing"] = firstMissing;
    std::cout << out.dump(2) << "\n";
  } else {
    for (const auto& p : problems)
      std::cout << p.file << (p.field.empty() ? "" : ": " + p.field) << ": " << p.reason << "\n";
    if (!complete)
      std::cout << "incomplete: " << hdr << " of " << total << " conditions have an HDR image (first missing: hdr/" << firstMissing
                << ".exr); resume the capture or simulation, or run `microdome hdr`\n";
    std::cout << (!problems.empty() ? std::to_string(problems.size()) + " problem(s)\n"
                  : complete        ? "session is consistent and complete\n"
                                    : "session is consistent so far, but incomplete\n");
  }
  return !problems.empty() || (a.has("complete") && !complete) ? kBadInput : kOk;
}

int runHistory(const std::vector<std::string>& argv) {
  const Args a(argv, {"json"});
  const Session s = openArg(a);
  if (a.has("json")) {
    std::cout << s.document()["history"].dump(2) << "\n";
    return kOk;
  }
  for (const auto& h : s.history())
    std::cout << h.time_utc << "  " << h.step << "  (MicroDome " << h.program_version << ")  " << h.parameters.dump()
              << "\n";
  return kOk;
}

const Registrar r1({"session info", "summarise a session folder",
                    "usage: microdome session info SESSION [--json]", runInfo});
const Registrar r2({"session check", "validate a session: files, sizes, journal (exit 3 on problems)",
                    "usage: microdome session check SESSION [--json] [--complete]\n"
                    "  Checks session.json, then every frame and HDR image the journal records, and counts the\n"
                    "  plan's conditions that have an HDR image: a capture or simulation that stopped part way\n"
                    "  is reported as incomplete (exit 0: it can be resumed; with --complete, exit 3).", runCheck});
const Registrar r3({"session history", "print a session's provenance history",
                    "usage: microdome session history SESSION [--json]", runHistory});
}  // namespace
}  // namespace md::cli
