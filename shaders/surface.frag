#version 330 core
// Flat-shaded surface with a head light. Faces whose outward normal (normals
// point out of the fluid, DESIGN.md) faces the camera can be cut away, so one
// looks into the closed domain: the near box walls and the top vanish, the
// terrain and the buildings inside stay.
in vec3 v_view_pos;
in vec4 v_colour;
noperspective in vec3 v_bary;

uniform int u_cull_outward;   // 1: discard front faces (outward normal towards the eye)
uniform int u_wireframe;      // 1: darken triangle edges
uniform vec3 u_wire_colour;
uniform float u_wire_width;   // in pixels
uniform float u_alpha;

out vec4 frag_colour;

void main() {
  if (u_cull_outward == 1 && gl_FrontFacing) discard;
  vec3 n = normalize(cross(dFdx(v_view_pos), dFdy(v_view_pos)));
  vec3 to_eye = normalize(-v_view_pos);
  float light = 0.35 + 0.65 * abs(dot(n, to_eye));
  vec3 c = v_colour.rgb * light;
  if (u_wireframe == 1) {
    vec3 d = fwidth(v_bary);
    vec3 a = smoothstep(vec3(0.0), d * u_wire_width, v_bary);
    float edge = 1.0 - min(min(a.x, a.y), a.z);
    c = mix(c, u_wire_colour, edge * 0.85);
  }
  frag_colour = vec4(c, v_colour.a * u_alpha);
}
