// Built when core/sim is not part of the build: the simulated camera cannot render and says so.
#include "core/util/error.hpp"
#include "devices/sim/physics_scene.hpp"

namespace md::dev {

struct PhysicsScene::Impl {};

PhysicsScene::PhysicsScene(const PhysicsSceneOptions&) {
  throw md::Error("simulated camera", "renderer", "MicroDome was built without core/sim, so the simulated camera cannot render");
}
PhysicsScene::~PhysicsScene() = default;
bool PhysicsScene::available() { return false; }
double PhysicsScene::objectFocusHeight(const PhysicsSceneOptions&) { return 0.0; }
int PhysicsScene::ledCount() const { return 0; }
int PhysicsScene::size() const { return 0; }
int PhysicsScene::bitDepth() const { return 12; }
double PhysicsScene::blackLevel() const { return 0; }
md::Rig PhysicsScene::rig() const { return {}; }
md::Rig PhysicsScene::trueRig() const { return {}; }
bool PhysicsScene::perturbed() const { return false; }
Json PhysicsScene::sensorJson() const { return Json::object(); }
Json PhysicsScene::sampleJson() const { return Json::object(); }
void PhysicsScene::writeGroundTruth(md::Session&, const std::vector<std::pair<std::string, double>>&) const {}
cv::Mat PhysicsScene::frame(const std::vector<float>&, double, double, double, double, std::uint64_t) const { return {}; }
cv::Mat PhysicsScene::radiance(const std::vector<float>&, double, double) const { return {}; }
cv::Mat PhysicsScene::allInFocusRadiance(const std::vector<float>&, double) const { return {}; }
cv::Mat PhysicsScene::inFocusStageZ() const { return {}; }
cv::Mat PhysicsScene::heightField() const { return {}; }
const PhysicsSceneOptions& PhysicsScene::options() const {
  static const PhysicsSceneOptions o;
  return o;
}
void PhysicsScene::releaseCache() const {}

}  // namespace md::dev
