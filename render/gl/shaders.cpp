// The GLSL sources of the scene's programs (shaders.hpp).
#include "render/gl/shaders.hpp"

namespace loopsim::render::shaders {

const char* const kSolidVs = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_model;
uniform mat4 u_view_proj;
uniform mat3 u_normal_matrix;
out vec3 v_world;
out vec3 v_normal;
void main() {
  vec4 w = u_model * vec4(a_position, 1.0);
  v_world = w.xyz;
  v_normal = u_normal_matrix * a_normal;
  gl_Position = u_view_proj * w;
}
)";

// Colours are linear; the output is gamma encoded with gamma 2 (sqrt: far
// cheaper than pow on llvmpipe, and close to sRGB for these colours).
const char* const kSolidFs = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
uniform vec3 u_albedo;
uniform float u_specular;
uniform float u_shininess;
uniform vec3 u_light;
uniform vec3 u_eye;
uniform vec3 u_up;
out vec4 o_colour;
void main() {
  vec3 N = normalize(v_normal);
  vec3 V = normalize(u_eye - v_world);
  float ndv = max(dot(N, V), 0.0);
  float ndl = max(dot(N, u_light), 0.0);
  vec3 H = normalize(u_light + V);
  float nh = max(dot(N, H), 0.0);
  float spec = u_specular * nh / (u_shininess - u_shininess * nh + nh) * step(0.0, dot(N, u_light));  // ~ nh^n (Schlick)
  vec3 ambient = mix(vec3(0.16, 0.15, 0.14), vec3(0.30, 0.33, 0.38), 0.5 + 0.5 * dot(N, u_up));
  vec3 c = u_albedo * (ambient + 0.95 * ndl + 0.22 * ndv) + vec3(spec);
  c *= 0.72 + 0.28 * sqrt(ndv);  // darker at grazing angles: crisp silhouettes
  o_colour = vec4(sqrt(clamp(c, 0.0, 1.0)), 1.0);
}
)";

const char* const kShadowFs = R"(#version 330 core
uniform float u_strength;
out vec4 o_colour;
void main() { o_colour = vec4(0.0, 0.0, 0.0, u_strength); }
)";

// Ground: a lit plane with anti-aliased grid lines (minor, major), opaque,
// fading radially into the sky colour behind it. Works in display (gamma) space.
const char* const kGridFs = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
uniform vec3 u_centre;
uniform vec3 u_axis_u;
uniform vec3 u_axis_v;
uniform float u_minor;
uniform float u_major;
uniform float u_fade0;
uniform float u_fade1;
uniform vec3 u_colour;
uniform vec3 u_sky_top;
uniform vec3 u_sky_bottom;
uniform float u_inv_height;
out vec4 o_colour;
// coverage of grid lines `width` px wide, spacing 1 in c; fw = fwidth(c)
float lines(vec2 c, vec2 fw, float width) {
  vec2 g = abs(fract(c - 0.5) - 0.5) / fw;
  float d = min(g.x, g.y);
  float fade = clamp(2.0 - 12.0 * max(fw.x, fw.y), 0.0, 1.0);  // lines fade out from 12 px cells to 6 px
  return clamp(0.5 * width + 0.5 - d, 0.0, 1.0) * fade;
}
void main() {
  vec3 r = v_world - u_centre;
  vec2 c = vec2(dot(r, u_axis_u), dot(r, u_axis_v));
  vec2 fw = max(fwidth(c), vec2(1e-6));
  float minor = lines(c / u_minor, fw / u_minor, 1.0);
  float major = lines(c / u_major, fw / u_major, 1.6);
  vec3 g = u_colour * (1.0 - 0.09 * minor) * (1.0 - 0.24 * major);
  vec3 sky = mix(u_sky_bottom, u_sky_top, gl_FragCoord.y * u_inv_height);
  float fade = clamp((length(c) - u_fade0) / (u_fade1 - u_fade0), 0.0, 1.0);
  o_colour = vec4(mix(g, sky, fade * fade * (3.0 - 2.0 * fade)), 0.0);  // alpha 0: smooth already
}
)";

// Sky: a vertical gradient over a full-screen triangle (no vertex buffer).
const char* const kSkyVs = R"(#version 330 core
out float v_y;
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2)) * 2.0 - 1.0;
  v_y = 0.5 * p.y + 0.5;
  gl_Position = vec4(p, 1.0, 1.0);  // at the far plane: drawn last, only where nothing else is
}
)";
const char* const kSkyFs = R"(#version 330 core
in float v_y;
uniform vec3 u_top;
uniform vec3 u_bottom;
out vec4 o_colour;
void main() { o_colour = vec4(mix(u_bottom, u_top, v_y), 0.0); }
)";

}  // namespace loopsim::render::shaders
