#pragma once
// GLSL 3.30 core sources of the camera (internal to camera.cpp).
namespace jezero::sim::shaders {

// One terrain patch: a grid of posts of one level of the height pyramid,
// placed relative to the camera (so float precision is spent near it), heights
// fetched per vertex. The view is nadir: clip w is the distance below the camera.
inline constexpr const char* kVertex = R"(#version 330 core
uniform int u_stride;          // vertices per index row
uniform ivec2 u_texel0;        // first post of the patch in this level
uniform ivec2 u_last;          // last post of this level
uniform vec2 u_edge;           // m, far terrain edge relative to post u_texel0
uniform sampler2D u_height;    // this level's heights, m (R32F)
uniform vec2 u_rel0;           // m, xy of post u_texel0 minus the camera's
uniform float u_cam_z;         // m
uniform float u_spacing;       // m, post spacing of this level
uniform float u_f;             // focal length / half sensor width
uniform vec2 u_depth;          // clip z = x * d + y
out vec2 v_local;              // m, xy relative to post u_texel0
void main() {
  ivec2 ij = ivec2(gl_VertexID % u_stride, gl_VertexID / u_stride);
  ivec2 t = min(u_texel0 + ij, u_last);
  vec2 local = min(vec2(t - u_texel0) * u_spacing, u_edge);
  float d = u_cam_z - texelFetch(u_height, t, 0).r;
  vec2 rel = u_rel0 + local;
  v_local = local;
  // North (+y) goes to the first row of the OSMesa buffer (y-up storage).
  gl_Position = vec4(rel.x * u_f, -rel.y * u_f, u_depth.x * d + u_depth.y, d);
}
)";

// Surface colour: the terrain's colour texture (mipmapped; alpha = coverage),
// then world-anchored detail below the grid scale: two tileable fBm fetches
// (each from the mip level whose texels match this frame's pixels, so
// octaves finer than a pixel fade to their mean and nothing aliases) and a seeded boulder field
// (one candidate per cell) with shadows, and the landing-site rings. camera.cpp
// prepends the GLSL version line and the #defines DETAIL (ground noise) and
// BOULDERS: llvmpipe runs both sides of every branch, so the variants are
// separate programs and each frame uses the one it needs.
inline constexpr const char* kFragment = R"(
in vec2 v_local;
uniform sampler2D u_colour;
uniform vec2 u_uv0;            // uv of local (0, 0)
uniform vec2 u_uv_scale;       // uv per m
uniform vec4 u_bounds;         // m, terrain extent in local coordinates
uniform sampler2D u_noise1;     // layer 1 (this frame's mip level only)
uniform sampler2D u_noise2;     // layer 2
uniform mat2 u_n1;             // noise coordinates = u_o + u_n * local
uniform vec2 u_o1;
uniform mat2 u_n2;
uniform vec2 u_o2;
uniform float u_noise_mean;
uniform float u_noise_amp;
uniform float u_cell;          // m, boulder cell size
uniform ivec2 u_cell0;         // cell holding local (0, 0)
uniform vec2 u_cell_frac;      // local (0, 0) inside that cell, in cells
uniform float u_boulder_p;     // chance that a cell holds a boulder
uniform vec2 u_boulder_r;      // m, min radius; (min / max radius)^2 (cumulative N(>r) ~ r^-2)
uniform uint u_seed;
uniform float u_px_m;          // m, ground width of one render pixel
uniform vec3 u_sun;            // unit vector towards the sun
uniform vec2 u_shadow;         // unit horizontal vector away from the sun
uniform vec2 u_origin;         // m, world xy of local (0, 0); the target is at the world origin
uniform vec2 u_mark;           // landing-site rings: contrast, fade-out radius (m)
out vec4 frag;

uint pcg(uint v) {
  uint s = v * 747796405u + 2891336453u;
  uint w = ((s >> ((s >> 28u) + 4u)) ^ s) * 277803737u;
  return (w >> 22u) ^ w;
}
float unit(uint h) { return float(h >> 8u) * (1.0 / 16777216.0); }

void main() {
  if (v_local.x < u_bounds.x || v_local.y < u_bounds.y || v_local.x > u_bounds.z ||
      v_local.y > u_bounds.w) discard;
  vec4 c = texture(u_colour, u_uv0 + v_local * u_uv_scale);
  if (c.a < 0.5) discard;
  vec3 rgb = c.rgb;
#ifdef DETAIL
  float n = texture(u_noise1, u_o1 + u_n1 * v_local).r + texture(u_noise2, u_o2 + u_n2 * v_local).r;
  rgb *= 1.0 + u_noise_amp * (n - 2.0 * u_noise_mean);
  // Landing-site rings, one per octave of distance (bright at r = 2^k m), and
  // a slower tint cycle (a factor of 16 in r) so that views an octave apart
  // differ. Rings narrower than about two render pixels fade to their mean
  // (no aliasing near the centre), and all of them beyond u_mark.y.
  float mr = max(length(u_origin + v_local), 0.01);
  float mu = log2(mr);
  float mfade = clamp(0.35 * mr / u_px_m - 1.0, 0.0, 1.0) * clamp(4.0 - 4.0 * mr / u_mark.y, 0.0, 1.0);
  float ring = u_mark.x * mfade * cos(6.2831853 * mu);
  float tint = 0.5 * u_mark.x * mfade * sin(1.5707963 * mu);
  rgb *= vec3(1.0 + ring + tint, 1.0 + ring, 1.0 + ring - tint);
#endif
#ifdef BOULDERS
  vec2 cf = u_cell_frac + v_local / u_cell;
  vec2 fl = floor(cf);
  ivec2 cell = u_cell0 + ivec2(fl);
  vec2 p = (cf - fl) * u_cell;
  uint h = pcg(uint(cell.x) * 73856093u ^ pcg(uint(cell.y) ^ u_seed));
  uint h2 = pcg(h);
  uint h3 = pcg(h2);
  // Inverse CDF of the truncated r^-2 law; the centre keeps the shadow in the cell.
  float r = u_boulder_r.x * inversesqrt(1.0 - unit(h2) * (1.0 - u_boulder_r.y));
  float margin = 2.5 * r;
  vec2 centre = vec2(margin) + vec2(unit(h3), unit(h3 * 2654435761u)) * (u_cell - 2.0 * margin);
  vec2 dv = p - centre;
  float aa = max(u_px_m, 1e-4);
  float fade = clamp(2.0 * r / aa, 0.0, 1.0);
  fade *= fade * step(unit(h), u_boulder_p);
  float cover = clamp((r - length(dv)) / aa + 0.5, 0.0, 1.0) * fade;
  float shadow = clamp((1.1 * r - length(dv - u_shadow * (1.3 * r))) / aa + 0.5, 0.0, 1.0) * fade;
  vec2 nxy = dv / r;
  float lit = clamp(0.3 + 0.9 * dot(vec3(nxy, sqrt(max(0.0, 1.0 - dot(nxy, nxy)))), u_sun), 0.25, 1.3);
  vec3 rock = mix(rgb, vec3(dot(rgb, vec3(0.3333))), 0.45) * (0.75 * lit);
  rgb = mix(rgb * (1.0 - 0.5 * shadow), rock, cover);
#endif
  // Pure black is reserved for "beyond the terrain".
  frag = vec4(max(rgb, vec3(6.0 / 255.0)), 1.0);
}
)";

}  // namespace jezero::sim::shaders
