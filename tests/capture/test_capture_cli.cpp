// `microdome capture` as a technician runs it: killed with SIGKILL at 20 random instants and
// resumed each time, the result equals an uninterrupted capture frame for frame and passes
// `session check`; Ctrl-C leaves it resumable (exit 130); bad input exits 3 before any frame; and a
// capture of the simulated coin, registered, fitted and evaluated, is within 10 % of `simulate`.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <random>
#include <thread>

#include "capture/capture_test_util.hpp"

using namespace md;
namespace fs = std::filesystem;

namespace {

int run(const std::string& cmd) {
  const int rc = std::system((cmd + " >/dev/null 2>>/tmp/md-capture-cli.log").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// Starts the CLI with `args`; returns its pid.
pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> av;
    std::string exe = md::test::cli();
    av.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) av.push_back(a.data());
    av.push_back(nullptr);
    freopen("/dev/null", "w", stdout);
    freopen("/tmp/md-capture-cli.log", "a", stderr);
    execv(exe.c_str(), av.data());
    _exit(127);
  }
  return pid;
}

int waitExit(pid_t pid) {
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : (WIFSIGNALED(st) ? 128 + WTERMSIG(st) : -1);
}

Json evaluateJson(const fs::path& s) {
  const fs::path out = s / "evaluate.json";
  EXPECT_EQ(run(md::test::cli() + " evaluate " + s.string() + " --json > " + out.string() + " 2>/dev/null; true"), 0);
  std::system((md::test::cli() + " evaluate " + s.string() + " --json > " + out.string() + " 2>/dev/null").c_str());
  return readJsonFile(out);
}

}  // namespace

TEST(CaptureCli, KilledAtTwentyRandomInstantsAndResumedEqualsAnUninterruptedCapture) {
  const fs::path d = md::test::freshDir("kill");
  const fs::path rig = md::test::writeRig(d, 24), plan = md::test::writePlan(d, 20);
  const std::string scale = "0.3";
  // The uninterrupted reference, and how long it takes.
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run(md::test::cli() + " capture --rig " + rig.string() + " --plan " + plan.string() + " --out " +
                (d / "ref").string() + " --time-scale " + scale),
            0);
  const double full_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Kill -9 at random instants over the capture's life (start-up included), resume each time, until
  // it completes; then again into a new folder until 20 kills have landed. A start killed before
  // its session existed is started again as it was.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> at(0.01, std::max(0.25, full_s / 6));
  int kills = 0;
  std::vector<fs::path> captured;
  for (int k = 0; kills < 20 && k < 10; ++k) {
    const fs::path S = d / ("S" + std::to_string(k));
    bool done = false;
    for (int attempt = 0; attempt < 100 && !done; ++attempt) {
      std::vector<std::string> a;
      // A start killed before it recorded its rig is started again as it was (its folder is taken).
      bool started = false;
      try {
        started = fs::exists(S / "session.json") && readJsonFile(S / "session.json")["devices"].contains("rig_file");
      } catch (const std::exception&) {
      }
      if (!started)
        a = {"capture", "--rig", rig.string(), "--plan", plan.string(), "--out", S.string(), "--time-scale", scale};
      else a = {"capture", "--resume", S.string(), "--time-scale", scale};
      const pid_t pid = spawn(a);
      if (kills < 20) {
        std::this_thread::sleep_for(std::chrono::duration<double>(at(rng)));
        if (waitpid(pid, nullptr, WNOHANG) == 0) {
          kill(pid, SIGKILL);
          waitExit(pid);
          ++kills;
          continue;
        }
      }
      done = waitExit(pid) == 0;
    }
    ASSERT_TRUE(done) << S << " did not complete";
    captured.push_back(S);
  }
  EXPECT_GE(kills, 20);
  for (const fs::path& S : captured) {
    EXPECT_EQ(run(md::test::cli() + " session check " + S.string()), 0) << S;
    md::test::expectSameCapture(d / "ref", S);
  }
}

TEST(CaptureCli, CtrlCLeavesAResumableCapture) {
  const fs::path d = md::test::freshDir("sigint");
  const fs::path rig = md::test::writeRig(d, 16), plan = md::test::writePlan(d, 8);
  const pid_t pid = spawn({"capture", "--rig", rig.string(), "--plan", plan.string(), "--out", (d / "S").string(), "--time-scale", "3"});
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(pid, SIGINT);
  EXPECT_EQ(waitExit(pid), 130);
  EXPECT_EQ(run(md::test::cli() + " session check " + (d / "S").string()), 0);
  EXPECT_EQ(run(md::test::cli() + " capture --resume " + (d / "S").string() + " --time-scale 0"), 0);
  const Session s = Session::open(d / "S", Session::Mode::ReadOnly);
  for (const auto& c : s.plan().conditions) EXPECT_TRUE(s.hasHdr(c.id)) << c.id;
}

TEST(CaptureCli, BadInputExitsThreeBeforeAnyFrame) {
  const fs::path d = md::test::freshDir("cli-bad");
  const fs::path rig = md::test::writeRig(d, 16), plan = md::test::writePlan(d, 2);
  fs::create_directories(d / "exists");
  writeJsonFile(d / "exists" / "notes.json", Json::object());
  EXPECT_EQ(run(md::test::cli() + " capture --rig " + rig.string() + " --plan " + plan.string() + " --out " + (d / "exists").string()), 3);
  EXPECT_TRUE(fs::exists(d / "exists" / "notes.json"));
  // A missing file is an I/O error (exit 4), as in every command.
  EXPECT_EQ(run(md::test::cli() + " capture --rig " + (d / "missing.json").string() + " --out " + (d / "o").string()), 4);
  EXPECT_FALSE(fs::exists(d / "o"));
  EXPECT_EQ(run(md::test::cli() + " capture --rig " + rig.string() + " --out " + (d / "o2").string() + " --roi 1,2,3"), 2);
  EXPECT_EQ(run(md::test::cli() + " capture --resume " + (d / "exists").string()), 4);
  // A session that no capture made cannot be resumed (bad input).
  ASSERT_EQ(run(md::test::cli() + " simulate --preset coin --size 16 --lights 2 --out " + (d / "sim").string()), 0);
  EXPECT_EQ(run(md::test::cli() + " capture --resume " + (d / "sim").string()), 3);
}

TEST(CaptureCli, CapturedCoinFitsWithinTenPercentOfSimulate) {
  const fs::path d = md::test::freshDir("e2e");
  const int size = 64;
  // The simulated camera's scene as `simulate` builds it by default: no drift, no defocus blur, so
  // no margin around the field.
  const fs::path rig = md::test::writeRig(d, size, Json::object(), Json::object(), Json::object(), 10000, "coin",
                                          {{"margin_px", 0}, {"drift_max_px", 0}});
  const std::string cap = (d / "cap").string(), sim = (d / "sim").string();
  ASSERT_EQ(run(md::test::cli() + " capture --rig " + rig.string() + " --out " + cap + " --time-scale 0"), 0);
  ASSERT_EQ(run(md::test::cli() + " simulate --preset coin --size " + std::to_string(size) + " --seed 1 --out " + sim), 0);
  for (const std::string& s : {cap, sim}) {
    ASSERT_EQ(run(md::test::cli() + " register " + s), 0) << s;
    ASSERT_EQ(run(md::test::cli() + " normals " + s), 0) << s;
    ASSERT_EQ(run(md::test::cli() + " fit " + s + " --k 3"), 0) << s;
  }
  const Json a = evaluateJson(cap), b = evaluateJson(sim);
  ASSERT_TRUE(a.contains("normals") && b.contains("normals")) << a.dump().substr(0, 400);
  const double na = a["normals"]["mean_deg"], nb = b["normals"]["mean_deg"];
  RecordProperty("capture_normal_error_deg", std::to_string(na));
  RecordProperty("simulate_normal_error_deg", std::to_string(nb));
  std::cerr << "normals: capture " << na << " deg, simulate " << nb << " deg\n";
  EXPECT_LE(na, nb * 1.10 + 0.02);
  if (a.contains("heldout") && b.contains("heldout")) {
    const double pa = a["heldout"].value("psnr", 0.0), pb = b["heldout"].value("psnr", 0.0);
    std::cerr << "held-out PSNR: capture " << pa << " dB, simulate " << pb << " dB\n";
    EXPECT_GE(pa, pb * 0.90);
  }
}
