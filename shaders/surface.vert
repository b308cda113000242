#version 330 core
// Triangles are drawn unindexed (three vertices each), so gl_VertexID % 3
// gives each corner its barycentric coordinate for the one-pass wireframe.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec4 a_colour;

uniform mat4 u_view;
uniform mat4 u_proj;

out vec3 v_view_pos;
out vec4 v_colour;
noperspective out vec3 v_bary;

void main() {
  vec4 p = u_view * vec4(a_position, 1.0);
  v_view_pos = p.xyz;
  v_colour = a_colour;
  int c = gl_VertexID % 3;
  v_bary = vec3(c == 0, c == 1, c == 2);
  gl_Position = u_proj * p;
}
