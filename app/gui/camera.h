#pragma once
// Orbit camera around a target, z up (City4CFD domains are z-up). Pure
// math, no GL: the controller and its tests use it without a window.
#include <glm/glm.hpp>

#include "core/geometry/vec3.h"

namespace urbanvoro::gui {

struct OrbitCamera {
  glm::vec3 target{0.0f};  // in scene coordinates (local coordinates minus Scene::shift)
  float distance = 10.0f;
  float yaw_deg = -60.0f;   // around z, from +x
  float pitch_deg = 30.0f;  // elevation above the xy plane
  float fov_deg = 40.0f;    // field of view across the narrower side of the view
  float scene_radius = 1.0f;

  glm::vec3 eye() const;
  glm::mat4 view() const;
  glm::mat4 projection(float aspect) const;

  /// Rotates by the given angles; pitch stays within (-89°, 89°) so "up" is defined.
  void orbit(float dyaw_deg, float dpitch_deg);
  /// Moves the target in the view plane by a drag of (dx, dy) pixels in a
  /// viewport `viewport_height` pixels tall, so the point under the cursor follows it.
  void pan(float dx_px, float dy_px, int viewport_height);
  /// Multiplies the distance by `factor` (< 1 moves closer).
  void zoom(float factor);
  /// Frames a box (scene coordinates): the target goes to its centre and the
  /// whole bounding sphere fits the vertical field of view.
  void fit(const BoundingBox& box);
};

}  // namespace urbanvoro::gui
