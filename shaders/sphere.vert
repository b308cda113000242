#version 330 core
// One instanced quad per sphere (ray-cast impostor): the quad faces the eye
// and is large enough to cover the sphere's silhouette under perspective.
layout(location = 0) in vec2 a_corner;          // (-1,-1) .. (1,1)
layout(location = 1) in vec4 a_center_radius;   // instance
layout(location = 2) in vec4 a_colour;          // instance
layout(location = 3) in vec3 a_normal;          // instance: outward surface normal (or 0)

uniform mat4 u_view;
uniform mat4 u_proj;
uniform float u_radius_scale;
uniform int u_cull_outward;  // hide spheres on faces cut away by the surface shader

out vec3 v_view_pos;
flat out vec3 v_center;
flat out float v_radius;
flat out vec4 v_colour;

void main() {
  float r = a_center_radius.w * u_radius_scale;
  vec3 c = (u_view * vec4(a_center_radius.xyz, 1.0)).xyz;
  vec3 n = mat3(u_view) * a_normal;
  if (u_cull_outward == 1 && dot(n, -c) > 0.0) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // outside the clip volume: nothing drawn
    return;
  }
  // The quad sits at the sphere's front (distance d - r from the eye): there
  // the silhouette cone has radius (d - r) tan(asin(r/d)) = r sqrt((d-r)/(d+r)) < r,
  // so a half-size of r covers it. With the eye inside, cover the whole view.
  float d = length(c);
  float k = d > r ? 1.0 : 100.0;
  vec3 to_eye = d > 0.0 ? -c / d : vec3(0, 0, 1);
  vec3 right = normalize(cross(abs(to_eye.y) < 0.99 ? vec3(0, 1, 0) : vec3(1, 0, 0), to_eye));
  vec3 up = cross(to_eye, right);
  vec3 p = c + to_eye * r + (right * a_corner.x + up * a_corner.y) * r * k;
  v_view_pos = p;
  v_center = c;
  v_radius = r;
  v_colour = a_colour;
  gl_Position = u_proj * vec4(p, 1.0);
}
