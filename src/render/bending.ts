/**
 * Progressive bending in the GPU preview (docs/bending.md, docs/app-bending.md). The terrain vertex shader bends the
 * locally deformed position with shaders/bending.glsl; this module owns what that GLSL reads (the table as a
 * samples×1 RGBA32F texture and the uniforms of bendingUniforms), and the CPU side of the same map for the
 * renderer's geometric answers: picking on the bent surface, glyphs at the bent q, and drags that unbend the
 * pointer's motion back into the flat frame in which the handles live.
 */
import * as THREE from 'three';
import type { Vec3 } from '../core/handle';
import {
  applyBendingRowsInto, bendingUniforms, bendPoint, compileBending, unbendPoint,
  type Bending, type BendingFrame, type BendingTable,
} from '../core/bending';
import type { SurfaceGrid } from './deformed-surface';
import { sharedDefines } from './glsl';
import bendingGlsl from '../../shaders/bending.glsl?raw';
import fullscreenVert from '../../shaders/fullscreen.vert.glsl?raw';

(THREE.ShaderChunk as Record<string, string>).berann_bending = bendingGlsl;

/** The uniforms of shaders/bending.glsl as three.js uniform objects; a material that includes the chunk shares them. */
export type BendingUniformSet = Record<string, THREE.IUniform>;

// The readback pass: one fragment per grid vertex, the same bend() the terrain shader runs.
const READBACK_FRAG = `precision highp float;
precision highp int;
precision highp sampler2D;
uniform sampler2D uPosition;
#include <berann_bending>
out vec4 outBent;
void main() {
  vec4 m = texelFetch(uPosition, ivec2(gl_FragCoord.xy), 0);
  bool valid = m.w >= NODATA_LIMIT;
  outBent = valid ? vec4(bend(m.xyz), 1.0) : vec4(0.0);
}`;

export class TerrainBending {
  readonly uniforms: BendingUniformSet;
  private table: BendingTable | null = null;
  private texture: THREE.DataTexture;

  constructor() {
    this.texture = tableTexture(new Float32Array(8), 2);
    this.uniforms = {
      uBendTable: { value: this.texture }, uBendEnabled: { value: 0 },
      uBendAxis: { value: new THREE.Vector2(0, 1) }, uBendAcross: { value: new THREE.Vector2(1, 0) },
      uBendSMin: { value: 0 }, uBendTMid: { value: 0 }, uBendLength: { value: 1 }, uBendBase: { value: 0 },
      uBendStep: { value: 1 }, uBendSamples: { value: 2 }, uBendExaggeration: { value: new THREE.Vector2(1, 1) },
      uBendHorizonK: { value: 0 },
    };
  }

  /** True when the view is bent (a bending that is not the identity). */
  get active(): boolean { return this.table !== null && !this.table.identity; }

  /** The compiled bending, or null when the view is flat. */
  get compiled(): BendingTable | null { return this.active ? this.table : null; }

  /** Sets the bending (null or flat: none). The frame must come from the finest level (bendingFrame). */
  set(b: Bending | null, frame: BendingFrame | null): void {
    if (b === null || frame === null) { this.table = null; this.uniforms.uBendEnabled.value = 0; return; }
    const tb = compileBending(frame, b);
    this.table = tb;
    const u = bendingUniforms(tb);
    if (tb.samples !== this.texture.image.width) {
      this.texture.dispose();
      this.texture = tableTexture(Float32Array.from(tb.rows), tb.samples);
      this.uniforms.uBendTable.value = this.texture;
    } else {
      (this.texture.image.data as Float32Array).set(tb.rows);
      this.texture.needsUpdate = true;
    }
    this.uniforms.uBendEnabled.value = u.enabled;
    (this.uniforms.uBendAxis.value as THREE.Vector2).set(u.axis[0], u.axis[1]);
    (this.uniforms.uBendAcross.value as THREE.Vector2).set(u.across[0], u.across[1]);
    this.uniforms.uBendSMin.value = u.sMin;
    this.uniforms.uBendTMid.value = u.tMid;
    this.uniforms.uBendLength.value = u.length;
    this.uniforms.uBendBase.value = u.base;
    this.uniforms.uBendStep.value = u.step;
    this.uniforms.uBendSamples.value = u.samples;
    (this.uniforms.uBendExaggeration.value as THREE.Vector2).set(u.exaggerationForeground, u.exaggerationBackground);
    this.uniforms.uBendHorizonK.value = u.horizonK;
  }

  /** Flat (locally deformed) model point → where the bent view shows it. */
  bend(v: Vec3): Vec3 {
    const tb = this.compiled;
    return tb ? bendPoint(tb.frame, tb, v) : v;
  }

  /** Bent model point → the flat (locally deformed) point that bends to it. */
  unbend(w: Vec3): Vec3 {
    const tb = this.compiled;
    return tb ? unbendPoint(tb.frame, tb, w) : w;
  }

  /**
   * The picking surface's displacement with the bending applied: RGBA per vertex, the TOTAL displacement
   * bent(v + d) − v, so DeformedSurface's positions are the bent ones the shader draws (within float32).
   * `local` is the GPU's RGBA displacement, or null for the undeformed terrain. Returns `local` when flat.
   */
  surfaceDisplacement(grid: SurfaceGrid, local: Float32Array | null): Float32Array | null {
    const tb = this.compiled;
    if (!tb) return local;
    const n = grid.width * grid.height;
    const d = { width: grid.width, height: grid.height, dx: new Float32Array(n), dy: new Float32Array(n), dz: new Float32Array(n) };
    if (local) for (let i = 0; i < n; i++) { d.dx[i] = local[i * 4]; d.dy[i] = local[i * 4 + 1]; d.dz[i] = local[i * 4 + 2]; }
    applyBendingRowsInto(grid, d, tb, d, 0, grid.height);
    const out = new Float32Array(n * 4);
    for (let i = 0; i < n; i++) {
      const ok = d.dx[i] === d.dx[i];
      out[i * 4] = ok ? d.dx[i] : 0; out[i * 4 + 1] = ok ? d.dy[i] : 0; out[i * 4 + 2] = ok ? d.dz[i] : 0; out[i * 4 + 3] = ok ? 1 : 0;
    }
    return out;
  }

  /**
   * The flat point at height `height` whose bent image lies on the model-space ray o + λ·d (λ > 0): what a
   * horizontal drag at that height grabs on the bent view. Null when the ray misses the bent image of that plane.
   * `extent` bounds the search (the DEM's size, metres).
   */
  rayToFlatHeight(o: Vec3, d: Vec3, height: number, extent: number): Vec3 | null {
    const tb = this.compiled;
    if (!tb) return null;
    const f = tb.frame;
    // The bent image of the plane z = height lies between these heights over (a margin around) the extent.
    let zLo = Infinity, zHi = -Infinity;
    const cx = f.axis[0] * (f.sMin + f.sMax) / 2 + f.across[0] * (f.tMin + f.tMax) / 2;
    const cy = f.axis[1] * (f.sMin + f.sMax) / 2 + f.across[1] * (f.tMin + f.tMax) / 2;
    const half = Math.max(f.length, f.tMax - f.tMin, 1) * 0.75;
    for (let i = -4; i <= 4; i++) {
      for (let j = -4; j <= 4; j++) {
        const s = (i / 4) * half, t = (j / 4) * half;
        const w = bendPoint(f, tb, [cx + f.axis[0] * s + f.across[0] * t, cy + f.axis[1] * s + f.across[1] * t, height]);
        zLo = Math.min(zLo, w[2]); zHi = Math.max(zHi, w[2]);
      }
    }
    const margin = 0.05 * (zHi - zLo) + 1;
    zLo -= margin; zHi += margin;
    // The ray's stretch between those heights (or, nearly level, a long stretch ahead).
    let l0 = 0, l1 = 4 * extent / Math.max(Math.hypot(d[0], d[1], d[2]), 1e-12);
    if (Math.abs(d[2]) > 1e-12) {
      const a = (zHi - o[2]) / d[2], b = (zLo - o[2]) / d[2];
      l0 = Math.max(0, Math.min(a, b)); l1 = Math.min(l1 + l0, Math.max(a, b));
    }
    if (!(l1 > l0)) return null;
    const at = (l: number): Vec3 => unbendPoint(f, tb, [o[0] + l * d[0], o[1] + l * d[1], o[2] + l * d[2]]);
    // March toward the first crossing from above, then bisect.
    const STEPS = 96;
    let lo = l0, gLo = at(lo)[2] - height;
    if (gLo < 0) return null;
    for (let k = 1; k <= STEPS; k++) {
      const l = l0 + ((l1 - l0) * k) / STEPS, g = at(l)[2] - height;
      if (g <= 0) {
        let hi = l;
        for (let it = 0; it < 60 && hi - lo > 1e-6 * (1 + hi); it++) {
          const m = (lo + hi) / 2;
          if (at(m)[2] - height > 0) lo = m; else hi = m;
        }
        const p = at((lo + hi) / 2);
        return [p[0], p[1], height];
      }
      lo = l; gLo = g;
    }
    return null;
  }

  /**
   * Reads back the bent positions of the terrain as the GPU computes them (the same bend() from the same table,
   * in a pass over the position texture): xyz per vertex, NaN where the DEM has no data. For tests.
   */
  readBentPositions(renderer: THREE.WebGLRenderer, position: THREE.Texture, width: number, height: number): Float32Array {
    const target = new THREE.WebGLRenderTarget(width, height, { type: THREE.FloatType, format: THREE.RGBAFormat, depthBuffer: false });
    target.texture.minFilter = target.texture.magFilter = THREE.NearestFilter;
    const material = new THREE.RawShaderMaterial({
      glslVersion: THREE.GLSL3, vertexShader: fullscreenVert, fragmentShader: READBACK_FRAG,
      defines: sharedDefines(), uniforms: { uPosition: { value: position }, ...this.uniforms },
    });
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute([-1, -1, 0, 3, -1, 0, -1, 3, 0], 3));
    const quad = new THREE.Mesh(geometry, material);
    quad.frustumCulled = false;
    const scene = new THREE.Scene();
    scene.add(quad);
    const previous = renderer.getRenderTarget(), scissor = renderer.getScissorTest();
    renderer.setRenderTarget(target);
    renderer.setScissorTest(false);
    renderer.render(scene, new THREE.Camera());
    const rgba = new Float32Array(width * height * 4);
    renderer.readRenderTargetPixels(target, 0, 0, width, height, rgba);
    renderer.setRenderTarget(previous);
    renderer.setScissorTest(scissor);
    target.dispose(); material.dispose(); geometry.dispose();
    const out = new Float32Array(width * height * 3);
    for (let i = 0; i < width * height; i++) {
      const ok = rgba[i * 4 + 3] > 0;
      out[i * 3] = ok ? rgba[i * 4] : NaN; out[i * 3 + 1] = ok ? rgba[i * 4 + 1] : NaN; out[i * 3 + 2] = ok ? rgba[i * 4 + 2] : NaN;
    }
    return out;
  }

  dispose(): void { this.texture.dispose(); }
}

function tableTexture(rows: Float32Array, samples: number): THREE.DataTexture {
  const t = new THREE.DataTexture(rows, samples, 1, THREE.RGBAFormat, THREE.FloatType);
  t.minFilter = t.magFilter = THREE.NearestFilter;
  t.needsUpdate = true;
  return t;
}
