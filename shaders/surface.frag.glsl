// The deformed surface's normals and fold flags, one texel per grid vertex (RGBA32F), computed once per edit from the
// position texture (shaders/gather.frag.glsl) so that a frame costs no more than an undeformed one.
//   xyz: unit normal in model space (z up, exaggeration 1; the terrain shader rescales z for the exaggeration),
//        central differences of the displaced neighbours (one-sided at borders and next to nodata);
//   w:   1 where the grid cell (col, row)–(col+1, row+1) is folded over: one of its two triangles has flipped (or
//        collapsed) its orientation in the plane, 0 otherwise — the definition of src/core/foldover.ts.
precision highp float;
precision highp int;
precision highp sampler2D;

uniform sampler2D uPosition;  // deformed model position xyz, w = original elevation (< NODATA_LIMIT: no data)
uniform ivec2 uSize;          // grid width, height
uniform float uOrientation;   // sign of the grid transform's determinant

out vec4 outSurface;

// The neighbour at n if it exists and has data, else the centre itself.
vec4 neighbour(ivec2 n, vec4 centre) {
  vec4 v = texelFetch(uPosition, clamp(n, ivec2(0), uSize - 1), 0);
  bool inside = n.x >= 0 && n.y >= 0 && n.x < uSize.x && n.y < uSize.y;
  return inside && v.w >= NODATA_LIMIT ? v : centre;
}

void main() {
  ivec2 c = ivec2(gl_FragCoord.xy);
  vec4 o = texelFetch(uPosition, c, 0);
  vec4 east = neighbour(c + ivec2(1, 0), o), west = neighbour(c - ivec2(1, 0), o);
  vec4 next = neighbour(c + ivec2(0, 1), o), prev = neighbour(c - ivec2(0, 1), o);
  vec3 n = cross(east.xyz - west.xyz, next.xyz - prev.xyz) * uOrientation;
  float len = length(n);
  n = len > 0.0 ? n / len : vec3(0.0, 0.0, 1.0);

  // Fold flag of the cell whose first corner is this vertex: triangles (A, B, C) and (B, D, C), A = (c, r),
  // B = (c+1, r), C = (c, r+1), D = (c+1, r+1), as the terrain mesh and the picking triangulate it.
  // east/next equal the centre exactly when B/C are missing or have no data; then the cell is not drawn.
  vec4 d = texelFetch(uPosition, min(c + 1, uSize - 1), 0);
  bool cell = c.x + 1 < uSize.x && c.y + 1 < uSize.y && o.w >= NODATA_LIMIT && d.w >= NODATA_LIMIT && east != o && next != o;
  float s1 = (east.x - o.x) * (next.y - o.y) - (east.y - o.y) * (next.x - o.x);
  float s2 = (d.x - east.x) * (next.y - east.y) - (d.y - east.y) * (next.x - east.x);
  float fold = cell && (s1 * uOrientation <= 0.0 || s2 * uOrientation <= 0.0) ? 1.0 : 0.0;
  outSurface = o.w >= NODATA_LIMIT ? vec4(n, fold) : vec4(0.0, 0.0, 1.0, 0.0);
}
