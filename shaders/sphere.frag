#version 330 core
// Exact sphere per fragment: intersect the eye ray with the sphere and write
// the hit's depth, so impostors intersect each other and the surface correctly.
in vec3 v_view_pos;
flat in vec3 v_center;
flat in float v_radius;
flat in vec4 v_colour;

uniform mat4 u_proj;
uniform float u_alpha;

out vec4 frag_colour;

void main() {
  vec3 dir = normalize(v_view_pos);  // ray from the eye (view-space origin)
  float b = dot(dir, v_center);
  float c = dot(v_center, v_center) - v_radius * v_radius;
  float disc = b * b - c;
  if (disc < 0.0) discard;
  float t = b - sqrt(disc);
  if (t < 0.0) t = b + sqrt(disc);  // eye inside the sphere: back side
  if (t < 0.0) discard;
  vec3 hit = dir * t;
  vec3 n = normalize(hit - v_center);
  float light = 0.3 + 0.7 * max(dot(n, -dir), 0.0);
  vec4 clip = u_proj * vec4(hit, 1.0);
  float ndc_z = clip.z / clip.w;
  gl_FragDepth = 0.5 * (gl_DepthRange.diff * ndc_z + gl_DepthRange.near + gl_DepthRange.far);
  frag_colour = vec4(v_colour.rgb * light, v_colour.a * u_alpha);
}
