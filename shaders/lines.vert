#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec4 a_colour;
uniform mat4 u_view;
uniform mat4 u_proj;
out vec4 v_colour;
void main() {
  v_colour = a_colour;
  vec4 p = u_proj * u_view * vec4(a_position, 1.0);
  // Pull lines slightly towards the eye so edges lying on the surface win the depth test.
  p.z -= 2e-4 * p.w;
  gl_Position = p;
}
