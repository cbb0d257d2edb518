#pragma once
#include <filesystem>
#include <functional>
#include <string>

#include "core/session/session.hpp"

namespace mdtest {

// A fresh temporary folder, removed (made writable first) when the fixture ends.
struct TempDir {
  TempDir();
  ~TempDir();
  std::filesystem::path path;
};

// A small rig (8 point lights, 16x12 camera) and a plan with 8 point conditions + one all-on.
md::Rig smallRig(int width = 16, int height = 12);
md::CapturePlan smallPlan(const md::Rig& rig);
md::Session makeSession(const std::filesystem::path& dir);

// Rewrites session.json through a JSON edit (to plant bad content), bypassing validation.
void editSessionJson(const std::filesystem::path& dir, const std::function<void(md::Json&)>& edit);

// Sets or clears the immutable attribute (chattr +i) of a folder; false where the file system or
// the process's capabilities do not allow it.
bool setImmutable(const std::filesystem::path& dir, bool on);

}  // namespace mdtest
