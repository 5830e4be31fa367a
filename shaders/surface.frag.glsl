// The deformed surface's normals and fold flags, one texel per grid vertex (RGBA32F), computed once per edit after the
// displacement pass so that a frame costs no more than an undeformed one.
//   xyz: unit normal in model space (z up, exaggeration 1; the terrain shader rescales z for the exaggeration),
//        central differences of the displaced neighbours (one-sided at borders and next to nodata);
//   w:   1 where the grid cell (col, row)–(col+1, row+1) is folded over: one of its two triangles has flipped its
//        orientation in the plane, 0 otherwise.
// Defines: NODATA_LIMIT, DEFORMED (0: the undeformed terrain, the displacement texture is not read).
precision highp float;
precision highp int;
precision highp sampler2D;

uniform sampler2D uElevation;
uniform sampler2D uDisplacement;
uniform ivec2 uSize;          // grid width, height
uniform vec2 uGridColAxis;
uniform vec2 uGridRowAxis;
uniform float uOrientation;   // sign of the grid transform's determinant

out vec4 outSurface;

// Deformed position relative to grid vertex (0, 0); w = 1 where the DEM has data.
vec4 vertexAt(ivec2 c) {
  float z = texelFetch(uElevation, c, 0).r;
  vec3 p = vec3(float(c.x) * uGridColAxis + float(c.y) * uGridRowAxis, z);
#if DEFORMED
  p += texelFetch(uDisplacement, c, 0).xyz;
#endif
  return vec4(p, z < NODATA_LIMIT ? 0.0 : 1.0);
}

// The neighbour at c + step if it exists and has data, else the centre itself.
vec4 neighbour(ivec2 c, ivec2 step, vec4 centre) {
  ivec2 n = c + step;
  if (n.x < 0 || n.y < 0 || n.x >= uSize.x || n.y >= uSize.y) return centre;
  vec4 v = vertexAt(n);
  return v.w > 0.0 ? v : centre;
}

void main() {
  ivec2 c = ivec2(gl_FragCoord.xy);
  vec4 o = vertexAt(c);
  if (o.w == 0.0) { outSurface = vec4(0.0, 0.0, 1.0, 0.0); return; }
  vec4 east = neighbour(c, ivec2(1, 0), o), west = neighbour(c, ivec2(-1, 0), o);
  vec4 next = neighbour(c, ivec2(0, 1), o), prev = neighbour(c, ivec2(0, -1), o);
  vec3 n = cross(east.xyz - west.xyz, next.xyz - prev.xyz) * uOrientation;
  float len = length(n);
  n = len > 0.0 ? n / len : vec3(0.0, 0.0, 1.0);

  // Fold flag of the cell whose first corner is this vertex: triangles (A, B, C) and (B, D, C), A = (c, r),
  // B = (c+1, r), C = (c, r+1), D = (c+1, r+1), as the terrain mesh and the picking triangulate it.
  float fold = 0.0;
  if (c.x + 1 < uSize.x && c.y + 1 < uSize.y) {
    vec4 b = vertexAt(c + ivec2(1, 0)), cc = vertexAt(c + ivec2(0, 1)), d = vertexAt(c + ivec2(1, 1));
    if (b.w > 0.0 && cc.w > 0.0 && d.w > 0.0) {
      float s1 = (b.x - o.x) * (cc.y - o.y) - (b.y - o.y) * (cc.x - o.x);
      float s2 = (d.x - b.x) * (cc.y - b.y) - (d.y - b.y) * (cc.x - b.x);
      fold = (s1 * uOrientation < 0.0 || s2 * uOrientation < 0.0) ? 1.0 : 0.0;
    }
  }
  outSurface = vec4(n, fold);
}
