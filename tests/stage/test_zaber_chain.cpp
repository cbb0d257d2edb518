// A daisy chain of three Zaber devices on one port (1 = Z, 2 = X, 3 = Y) in the emulator: the
// driver's optional X and Y axes, per-device addressing and limits, the broadcast, and one device
// of the chain that stops answering.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <QElapsedTimer>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "devices/stage/zaber_emulator.hpp"
#include "devices/stage/zaber_protocol.hpp"
#include "devices/stage/zaber_stage.hpp"
#include "devices_api/device_test_util.hpp"

using namespace md::dev;
using md::dev::test::Recorder;

namespace {
constexpr double kStep = 0.047625;

ZaberEmulatorOptions chain() {
  ZaberEmulatorOptions o;
  o.chain = {{1, kStep, 25000.0, 5000.0, 5.0, false},   // Z
             {2, kStep, 50000.0, 10000.0, 5.0, false},  // X: a longer travel, so the limits are per device
             {3, kStep, 25000.0, 10000.0, 5.0, false}}; // Y
  return o;
}

ZaberStageOptions optionsFor(const ZaberEmulator& emu) {
  ZaberStageOptions o;
  o.port = emu.portPath();
  o.z = {1, 1, kStep};
  o.x = ZaberAxisConfig{2, 1, kStep};
  o.y = ZaberAxisConfig{3, 1, kStep};
  o.reply_timeout_ms = 300;
  o.retries = 1;
  o.reconnect_interval_ms = 100;
  return o;
}

// Reads the lines the chain sends for `ms` milliseconds.
std::vector<std::string> readLines(int fd, int ms) {
  std::vector<std::string> lines;
  std::string buf;
  QElapsedTimer t;
  t.start();
  while (t.elapsed() < ms) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 10) <= 0) continue;
    char c[256];
    const ssize_t n = ::read(fd, c, sizeof c);
    if (n <= 0) continue;
    buf.append(c, size_t(n));
    size_t nl;
    while ((nl = buf.find('\n')) != std::string::npos) {
      lines.push_back(buf.substr(0, nl));
      buf.erase(0, nl + 1);
    }
  }
  return lines;
}
}  // namespace

TEST(ZaberChain, DrivesZXAndYOnThreeDevicesOfOnePort) {
  ZaberEmulator emu(chain());
  ZaberStage stage("stage", optionsFor(emu));
  openSync(stage);
  EXPECT_EQ(stage.axes(), (QList<Axis>{Axis::X, Axis::Y, Axis::Z}));
  EXPECT_NEAR(stage.limits(Axis::X).max_um, 50000.0, kStep);  // device 2's own limit.max
  EXPECT_NEAR(stage.limits(Axis::Y).max_um, 25000.0, kStep);
  EXPECT_NEAR(stage.limits(Axis::Z).max_um, 25000.0, kStep);
  EXPECT_FALSE(emu.homed(2));

  homeSync(stage, 10000);
  EXPECT_TRUE(emu.homed(1) && emu.homed(2) && emu.homed(3));

  // X and Y move at once, each on its own device; Z stays.
  const int z_before = emu.commandsTo(1);
  const quint64 rx = stage.moveAbsolute(Axis::X, 5000.0);
  const quint64 ry = stage.moveAbsolute(Axis::Y, 1500.0);
  std::map<quint64, double> finished;
  QObject ctx;
  QObject::connect(&stage, &Stage::moveFinished, &ctx, [&](quint64 r, Axis, double um) { finished[r] = um; });
  QElapsedTimer t;
  t.start();
  ASSERT_TRUE(waitUntil([&] { return finished.count(rx) && finished.count(ry); }, 10000));
  // 5 mm at device 2's 10 mm/s: the driver waited for the motion.
  EXPECT_GE(t.elapsed(), 490);
  EXPECT_NEAR(finished[rx], 5000.0, kStep);
  EXPECT_NEAR(finished[ry], 1500.0, kStep);
  EXPECT_NEAR(emu.position_um(2), 5000.0, kStep);
  EXPECT_NEAR(emu.position_um(3), 1500.0, kStep);
  EXPECT_EQ(emu.positionMicrosteps(1), 0);
  EXPECT_EQ(emu.commandsTo(1), z_before);  // nothing addressed to the Z device

  EXPECT_NEAR(moveRelativeSync(stage, Axis::Z, 200.0, 5000), 200.0, kStep);
  EXPECT_NEAR(emu.position_um(1), 200.0, kStep);
  EXPECT_NEAR(readPositionSync(stage, Axis::X), 5000.0, kStep);
  // Beyond Y's travel (but within X's): refused before the chain.
  const int before = emu.commandsReceived();
  EXPECT_THROW(moveAbsoluteSync(stage, Axis::Y, 30000.0, 2000), DeviceFailure);
  EXPECT_EQ(emu.commandsReceived(), before);
}

TEST(ZaberChain, BroadcastIsAnsweredByEveryDeviceInChainOrder) {
  ZaberEmulator emu(chain());
  const int fd = ::open(emu.portPath().c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(fd, 0);
  const std::string cmd = "/0 0 get pos\n";
  ASSERT_EQ(::write(fd, cmd.data(), cmd.size()), ssize_t(cmd.size()));
  const auto lines = readLines(fd, 150);
  ASSERT_EQ(lines.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const auto r = zaber::parseReply(lines[size_t(k)]);
    ASSERT_TRUE(r) << lines[size_t(k)];
    EXPECT_EQ(r->device, k + 1);
    EXPECT_TRUE(r->ok);
    EXPECT_EQ(r->warning, "WR");  // none homed yet
  }
  // A device number the chain lacks is never answered (the driver's timeout covers it).
  const std::string none = "/7 1 get pos\n";
  ASSERT_EQ(::write(fd, none.data(), none.size()), ssize_t(none.size()));
  EXPECT_TRUE(readLines(fd, 120).empty());
  // One device addressed: one reply, from it.
  const std::string two = "/2 1 5 get limit.max\n";
  ASSERT_EQ(::write(fd, two.data(), two.size()), ssize_t(two.size()));
  const auto l2 = readLines(fd, 120);
  ASSERT_EQ(l2.size(), 1u);
  const auto r2 = zaber::parseReply(l2[0]);
  ASSERT_TRUE(r2);
  EXPECT_EQ(r2->device, 2);
  EXPECT_EQ(r2->id, 5);
  EXPECT_EQ(r2->data, std::to_string(std::llround(50000.0 / kStep)));
  ::close(fd);
}

TEST(ZaberChain, ADeviceOfTheChainThatStopsAnsweringIsATimeoutNamingItThenReconnects) {
  ZaberEmulator emu(chain());
  ZaberStage stage("stage", optionsFor(emu));
  Recorder rec(stage);
  openSync(stage);
  homeSync(stage, 10000);
  emu.setSilent(3, true);  // Y
  QElapsedTimer t;
  t.start();
  try {
    moveAbsoluteSync(stage, Axis::Y, 100.0, 5000);
    FAIL() << "a silent Y device moved";
  } catch (const DeviceFailure& e) {
    EXPECT_EQ(e.error().kind, DeviceError::Kind::Timeout);
    EXPECT_TRUE(e.error().reason.contains("'/3 1")) << e.error().reason.toStdString();
  }
  EXPECT_LT(t.elapsed(), 2000);
  EXPECT_EQ(stage.state(), DeviceState::Error);
  EXPECT_NEAR(emu.position_um(3), 0.0, kStep);
  const int opened = rec.opened;
  emu.setSilent(3, false);
  ASSERT_TRUE(waitUntil([&] { return rec.opened > opened; }, 5000));
  EXPECT_NEAR(moveAbsoluteSync(stage, Axis::Y, 100.0, 5000), 100.0, kStep);
  EXPECT_NEAR(emu.position_um(3), 100.0, kStep);
}
