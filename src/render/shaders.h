#pragma once
// The renderer's GLSL shaders (OpenGL 3.3 core, run by llvmpipe), as raw string literals.
// Private to src/render: renderer.cc compiles and links them (docs/rendering.md).

namespace roadschool::render {

// llvmpipe runs shaders on the CPU, 8 pixels at a time, and executes both
// sides of every branch: the camera lights and fogs per vertex and keeps the
// per-pixel work to what needs it (the facades' windows, the headlights at night).

// BEV: 2D triangles (static, or a unit quad placed by an instance) into one
// channel's viewport of a tall single-channel target: [C, H, W] as read back
inline constexpr const char* kBevVertex = R"(#version 330 core
layout(location = 0) in vec2 a_pos;
layout(location = 3) in vec4 i_pose;   // x, y, z, cos(yaw)
layout(location = 4) in vec4 i_scale;  // length, width, height, sin(yaw)
uniform vec4 u_ego;   // x, y, cos(yaw), sin(yaw)
uniform vec3 u_px;    // pixels per metre, ego column, ego row (from the top)
uniform vec2 u_size;  // width, height [px]
void main() {
  float c = i_pose.w, s = i_scale.w;
  vec2 p = a_pos * i_scale.xy;
  vec2 w = vec2(c * p.x - s * p.y, s * p.x + c * p.y) + i_pose.xy;
  vec2 d = w - u_ego.xy;
  float fwd = u_ego.z * d.x + u_ego.w * d.y;
  float left = -u_ego.w * d.x + u_ego.z * d.y;
  float col = u_px.y - left * u_px.x;
  float row = u_px.z - fwd * u_px.x;
  // GL row 0 is the first row read back: the top of the picture
  gl_Position = vec4(col / u_size.x * 2.0 - 1.0, row / u_size.y * 2.0 - 1.0, 0.0, 1.0);
}
)";

inline constexpr const char* kBevFragment = R"(#version 330 core
uniform float u_value;
out vec4 o_color;
void main() { o_color = vec4(u_value); }
)";

// shared by the camera's shaders
inline constexpr const char* kCommon = R"(
uniform vec3 u_sky_zenith;
uniform vec3 u_sky_horizon;
uniform vec3 u_sun_dir;
uniform vec3 u_sun;
uniform vec3 u_fog;
uniform float u_night;
uniform float u_exposure;
vec3 sky(vec3 d) { return mix(u_sky_horizon, u_sky_zenith, clamp(d.z * 1.6, 0.0, 1.0)); }
float hash(vec2 p) {  // cheap, no sin: D. Hoskins' hash12
  vec3 p3 = fract(vec3(p.xyx) * 0.1031);
  p3 += dot(p3, p3.yzx + 33.33);
  return fract((p3.x + p3.y) * p3.z);
}
)";

// camera surfaces: lit, reflected and fogged per vertex. STATIC: the map's
// triangles, in world coordinates, lit once per condition on the CPU (a_lit);
// INSTANCED: unit meshes placed, tinted and lit here. FACADE adds window
// coordinates, WET reflections of the sky on roads, NIGHT the varyings the
// fragment shader's headlights need.
inline constexpr const char* kLitVertex = R"(
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec4 a_color;  // albedo rgb, material / 255
#ifdef INSTANCED
layout(location = 3) in vec4 i_pose;   // x, y, z, cos(yaw)
layout(location = 4) in vec4 i_scale;  // length, width, height, sin(yaw)
layout(location = 5) in vec4 i_tint;   // rgb, _
uniform vec3 u_ambient;
uniform vec3 u_bounce;
#else
layout(location = 6) in vec4 a_lit;    // lit colour / 2, reflectivity (facades: light / 2)
#endif
uniform mat4 u_view_proj;
uniform vec3 u_cam;
uniform float u_fog_density;
uniform vec2 u_fade;   // distance haze: start, end [m]
uniform float u_wet;
out vec3 v_color;
#ifndef FACADE
out float v_alpha;
#endif
#if defined(NIGHT) && !defined(FACADE)
out vec3 v_albedo;
out vec3 v_world;
out vec3 v_normal;
#endif
#ifdef FACADE
out vec2 v_uv;      // window texture: one tile is 8 x 8 windows of 3 m x 3.2 m
out vec3 v_glass;   // a window's colour, lit and fogged
#endif
void main() {
  int m = int(a_color.a * 255.0 + 0.5);
  vec3 albedo = a_color.rgb;
  float spec = 0.0;
#ifdef INSTANCED
  float c = i_pose.w, s = i_scale.w;
  vec3 p = a_pos * i_scale.xyz;
  vec3 w = vec3(c * p.x - s * p.y, s * p.x + c * p.y, p.z) + i_pose.xyz;
  vec3 n0 = a_normal / i_scale.xyz;
  vec3 n = normalize(vec3(c * n0.x - s * n0.y, s * n0.x + c * n0.y, n0.z));
  vec3 emit = vec3(0.0);
  if (m == 0) {
    albedo *= i_tint.rgb;                    // paint
  } else if (m == 2) {                       // signal lamps glow in their colour
    emit = i_tint.rgb * (1.0 + 1.4 * u_night);
    albedo = i_tint.rgb * 0.15;
  } else if (m == 11) {
    emit = u_night * vec3(0.9, 0.06, 0.04);  // tail lights
  } else if (m == 12) {
    emit = u_night * vec3(1.4, 1.35, 1.2);   // headlights
  } else if (m == 9) {
    spec = 0.5;                              // car glass
  }
  float ndl = max(dot(n, u_sun_dir), 0.0);
  vec3 light = u_ambient * (0.55 + 0.45 * n.z) + u_bounce * (0.5 - 0.5 * n.z) + u_sun * ndl;
  vec3 col = albedo * light + emit;
#else
  vec3 w = a_pos;
  vec3 n = a_normal;
  vec3 col = a_lit.rgb * 2.0;
#ifndef FACADE
  spec = a_lit.a;
  if (m == 6) {  // a facade too far for its windows: their average
    col = mix(col, vec3(0.10, 0.12, 0.15) * a_lit.a * 2.0, 0.22) + u_night * 0.09 * vec3(1.0, 0.78, 0.45);
    spec = 0.0;
  }
#endif
#endif
  vec3 to_cam = u_cam - w;
  float dist = length(to_cam);
#if defined(WET) || defined(INSTANCED)
  if (spec > 0.0) {
    vec3 v = to_cam / max(dist, 1e-3);
    vec3 r = reflect(-v, n);
    float k = 1.0 - max(dot(n, v), 0.0);
    k *= k;
    float fres = spec * (0.25 + 0.75 * k * k);
    col = mix(col, sky(r) * (0.8 - 0.7 * u_night), fres) + u_sun * pow(max(dot(r, u_sun_dir), 0.0), 24.0) * spec;
  }
#endif
  float fog = max(1.0 - exp(-u_fog_density * dist), smoothstep(u_fade.x, u_fade.y, dist));
  v_color = mix(col, u_fog, fog) * u_exposure;
#ifndef FACADE
  v_alpha = 1.0;
#ifdef INSTANCED
  if (m == 8) {                              // blob shadow
    v_color = vec3(0.0);
    v_alpha = 0.5 * (1.0 - fog) * (1.0 - 0.6 * u_night);
  }
#endif
#endif
#if defined(NIGHT) && !defined(FACADE)
  v_albedo = albedo * (1.0 - 0.3 * u_wet) * (1.0 - fog) * u_exposure;
  v_world = w;
  v_normal = n;
#endif
#ifdef FACADE
  vec2 t = vec2(-n.y, n.x);
  v_uv = vec2(dot(w.xy, t) / 24.0, w.z / 25.6);
  vec3 glass = vec3(0.10, 0.12, 0.15) * a_lit.a * 2.0 + 0.22 * u_sky_horizon * (1.0 - 0.9 * u_night);
  v_glass = mix(glass, u_fog, fog) * u_exposure;
#endif
  gl_Position = u_view_proj * vec4(w, 1.0);
}
)";

inline constexpr const char* kLitFragment = R"(
in vec3 v_color;
in float v_alpha;
#ifdef NIGHT
in vec3 v_albedo;
in vec3 v_world;
in vec3 v_normal;
uniform vec3 u_head_pos;   // the ego's headlights
uniform vec3 u_head_dir;
#endif
out vec4 o_color;
void main() {
  vec3 c = v_color;
#ifdef NIGHT
  vec3 l = u_head_pos - v_world;
  float d2 = dot(l, l);
  l *= inversesqrt(d2);
  float cone = smoothstep(0.82, 0.97, dot(-l, u_head_dir));
  c += v_albedo * vec3(2.2, 2.1, 1.9) * (cone / (1.0 + d2 / 500.0) * max(dot(v_normal, l), 0.0));
#endif
  o_color = vec4(c, v_alpha);
}
)";

// facades: a grid of windows over the lit wall, some lit at night (a few ALU
// operations: cheaper in llvmpipe than a texture fetch)
inline constexpr const char* kFacadeFragment = R"(
in vec3 v_color;
in vec2 v_uv;
out vec4 o_color;
in vec3 v_glass;
void main() {
  vec2 cell = v_uv * 8.0;   // one window every 3 m along, every 3.2 m up
  vec2 f = fract(cell);
  float window = step(0.25, f.x) * step(f.x, 0.75) * step(0.375, f.y) * step(f.y, 0.875);
  vec3 glass = v_glass;
#ifdef NIGHT
  vec2 k = floor(cell);
  glass += step(0.58, hash(k)) * vec3(1.0, 0.78, 0.45) * u_exposure;
#endif
  o_color = vec4(mix(v_color, glass, window), 1.0);
}
)";

// sky: a screen-covering grid whose vertex colours the CPU computes per frame
// (gradient, sun glow, clouds, fog), drawn last at depth 1 where nothing else is
inline constexpr const char* kSkyVertex = R"(#version 330 core
layout(location = 0) in vec2 a_ndc;
layout(location = 1) in vec3 a_color;
out vec3 v_color;
void main() {
  v_color = a_color;
  gl_Position = vec4(a_ndc, 1.0, 1.0);
}
)";

inline constexpr const char* kSkyFragment = R"(#version 330 core
in vec3 v_color;
out vec4 o_color;
void main() { o_color = vec4(v_color, 1.0); }
)";

// rain: streaks as thin quads made from gl_VertexID, falling with time
inline constexpr const char* kRainVertex = R"(#version 330 core
uniform float u_time;
uniform float u_aspect;
out float v_alpha;
float h1(float x) { return fract(sin(x * 12.9898) * 43758.5453); }
void main() {
  int streak = gl_VertexID / 6;
  int corner = gl_VertexID % 6;
  float id = float(streak);
  float x = h1(id) * 2.2 - 1.1;
  float speed = 1.6 + h1(id + 0.5) * 1.2;   // screen heights per second
  float y = 1.2 - fract(h1(id + 0.25) + u_time * speed) * 2.4;
  float len = 0.10 + 0.12 * h1(id + 0.75);
  float wid = 0.006;
  vec2 a = vec2(x, y), b = vec2(x - 0.03 * len, y - len);  // slanted down
  vec2 side = vec2(wid, 0.0);
  vec2 q[6] = vec2[](a - side, a + side, b + side, a - side, b + side, b - side);
  v_alpha = 0.18 + 0.12 * h1(id + 0.9);
  gl_Position = vec4(q[corner].x, -q[corner].y, 0.0, 1.0);  // y flipped as the scene
}
)";

inline constexpr const char* kRainFragment = R"(#version 330 core
uniform vec3 u_tint;
in float v_alpha;
out vec4 o_color;
void main() { o_color = vec4(u_tint, v_alpha); }
)";

}  // namespace roadschool::render
