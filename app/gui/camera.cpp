#include "app/gui/camera.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace urbanvoro::gui {

glm::vec3 OrbitCamera::eye() const {
  const float yaw = glm::radians(yaw_deg), pitch = glm::radians(pitch_deg);
  const glm::vec3 dir(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw),
                      std::sin(pitch));
  return target + dir * distance;
}

glm::mat4 OrbitCamera::view() const {
  return glm::lookAt(eye(), target, glm::vec3(0, 0, 1));
}

glm::mat4 OrbitCamera::projection(float aspect) const {
  // Near/far hug the scene's bounding sphere; near never reaches 0 so the
  // 24-bit depth buffer keeps its precision even with the eye inside the domain.
  const float r = std::max(scene_radius, 1e-6f);
  const float far_plane = distance + 2.0f * r;
  const float near_plane = std::max(distance - 2.0f * r, far_plane * 1e-4f);
  // fov_deg applies to the narrower side, so a fitted scene stays whole in a tall view too.
  aspect = std::max(aspect, 1e-3f);
  float fov = glm::radians(fov_deg);
  if (aspect < 1.0f) fov = 2.0f * std::atan(std::tan(fov * 0.5f) / aspect);
  return glm::perspective(fov, aspect, near_plane, far_plane);
}

void OrbitCamera::orbit(float dyaw, float dpitch) {
  yaw_deg = std::fmod(yaw_deg + dyaw, 360.0f);
  pitch_deg = std::clamp(pitch_deg + dpitch, -89.0f, 89.0f);
}

void OrbitCamera::pan(float dx_px, float dy_px, int viewport_height) {
  const glm::mat4 v = view();
  const glm::vec3 right(v[0][0], v[1][0], v[2][0]);
  const glm::vec3 up(v[0][1], v[1][1], v[2][1]);
  // World units per pixel at the target's depth.
  const float units = 2.0f * distance * std::tan(glm::radians(fov_deg) * 0.5f) /
                      static_cast<float>(std::max(viewport_height, 1));
  target += (-dx_px * right + dy_px * up) * units;
}

void OrbitCamera::zoom(float factor) {
  if (!(factor > 0)) return;
  distance = std::clamp(distance * factor, scene_radius * 1e-4f, scene_radius * 1e3f);
}

void OrbitCamera::fit(const BoundingBox& box) {
  if (box.empty()) return;
  const Vec3 c = box.center();
  target = glm::vec3(static_cast<float>(c.x), static_cast<float>(c.y), static_cast<float>(c.z));
  scene_radius = std::max(static_cast<float>(box.diagonal() * 0.5), 1e-6f);
  distance = scene_radius / std::sin(glm::radians(fov_deg) * 0.5f) * 1.05f;
}

}  // namespace urbanvoro::gui
