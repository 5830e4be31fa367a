/**
 * The GPU passes that run once per edit: the deformation (control-point texture → displacement texture), the surface
 * (displacement → normals and fold flags) and the fold count (fold flags → a small texture of per-block sums).
 * Each is a full-screen triangle drawn into a float render target with one texel per grid vertex.
 */
import * as THREE from 'three';
import type { ControlPoint } from '../core/handle';
import type { DeformationParams } from '../core/deformation/params';
import { foldFreeRadials, foldFreeStep } from '../core/deformation/fold-free';
import { FOLD_BLOCK, FoldFreeSearch, blocksToCheck, foldedCellsInBlocks } from '../core/deformation/step-search';
import { REPAIR_BUDGET, foldRepairs, type RepairBudget } from '../core/deformation/fold-repair';
import { verticalDisplacement } from '../core/deformation/reference';
import type { GridTransform } from '../core/model-space';
import { KIND_CODE, MAX_HANDLES } from '../core/deformation/constants';
import { flag, sharedDefines } from './glsl';
import fullscreenVert from '../../shaders/fullscreen.vert.glsl?raw';
import deformationFrag from '../../shaders/deformation.frag.glsl?raw';
import surfaceFrag from '../../shaders/surface.frag.glsl?raw';
import foldCountFrag from '../../shaders/foldcount.frag.glsl?raw';
import gatherFrag from '../../shaders/gather.frag.glsl?raw';
import repairFrag from '../../shaders/repair.frag.glsl?raw';
import incrementFrag from '../../shaders/increment.frag.glsl?raw';
import mlsIncrementFrag from '../../shaders/mls-increment.frag.glsl?raw';
import weightsGlsl from '../../shaders/weights.glsl?raw';
import mlsGlsl from '../../shaders/mls.glsl?raw';

// The weight functions shared by the deformation and increment passes (#include <berann_weights>), and the rigid MLS
// displacement from its sums, shared by the deformation pass and the MLS increment (#include <berann_mls>).
(THREE.ShaderChunk as Record<string, string>).berann_weights = weightsGlsl;
(THREE.ShaderChunk as Record<string, string>).berann_mls = mlsGlsl;

/** Most moved handles one increment takes; more, and the deformation is evaluated afresh. */
const MAX_MOVED = 16;
/** Increments in a row before a full evaluation bounds their float32 rounding. */
const MAX_INCREMENTS = 64;

/** Grid vertices per fragment of the deformation pass (one per render target; WebGL2 guarantees 4). */
const BLOCK_COLUMNS = 4;


function floatTarget(width: number, height: number, count = 1): THREE.WebGLRenderTarget {
  return new THREE.WebGLRenderTarget(width, height, {
    count,
    type: THREE.FloatType, format: THREE.RGBAFormat, minFilter: THREE.NearestFilter, magFilter: THREE.NearestFilter,
    depthBuffer: false, stencilBuffer: false, generateMipmaps: false,
  });
}

function passMaterial(fragmentShader: string, uniforms: Record<string, THREE.IUniform>, defines: Record<string, string>) {
  return new THREE.RawShaderMaterial({
    glslVersion: THREE.GLSL3, vertexShader: fullscreenVert, fragmentShader, uniforms,
    defines: { ...sharedDefines(), ...defines }, depthTest: false, depthWrite: false,
  });
}

export interface GridInfo {
  width: number;
  height: number;
  transform: GridTransform;
  /** The vertices' elevations (NaN: no data), for the fold-free step search's check on the CPU; without them each
   *  doubling is evaluated whole. */
  elevations?: Float32Array;
}

/**
 * A handle's position anchored to the grid: the grid vertex (col, row) nearest to it (clamped to the grid) and its
 * offset from that vertex, computed in float64. The shader forms p − v as offset − ((c − col)·a1 + (r − row)·a2)
 * (per axis) with exact integers c − col, r − row, so the difference keeps float32's RELATIVE precision: a handle on a
 * vertex is exactly on it, and one 1 m away is 1 m away to ~1e-7 m. Absolute float32 coordinates (km-sized) would be
 * off by millimetres, which at low exponents (α = 0.1) moves a coincident vertex far from its handle's target.
 */
function anchor(grid: GridInfo, x: number, y: number): { col: number; row: number; ox: number; oy: number } {
  const a = grid.transform, det = a[1] * a[5] - a[2] * a[4];
  const fc = ((x - a[0]) * a[5] - (y - a[3]) * a[2]) / det, fr = ((y - a[3]) * a[1] - (x - a[0]) * a[4]) / det;
  const col = Math.min(grid.width - 1, Math.max(0, Math.round(fc))), row = Math.min(grid.height - 1, Math.max(0, Math.round(fr)));
  return { col, row, ox: x - (a[0] + col * a[1] + row * a[2]), oy: y - (a[3] + col * a[4] + row * a[5]) };
}

/** Rows of the control-point texture (docs/rendering.md). */
const CONTROL_POINT_ROWS = 4;

interface PackedControlPoints {
  /** Texture width: the number of handles, at least 1 (a texture cannot be empty) and at least the minWidth asked for. */
  width: number;
  count: number;
  radialCount: number;
  horizontalCount: number;
  data: Float32Array;
}

/**
 * The control-point texture (RGBA32F, CONTROL_POINT_ROWS rows):
 *   row 0, column i: o.x, o.y, p.z, 4·col + kind code  (handle i: offset o of p from its anchor vertex (col, row))
 *   row 1, column i: u.x, u.y, u.z, row                (u = q − p, subtracted in float64)
 *   row 2, column j: p.x, p.y, radius, strength        (the j-th radial handle with radius > 0 and strength ≠ 0)
 *   row 3, column j: p.x, p.y, u.x, u.y                (the j-th non-vertical handle: the MLS rotation's second loop)
 * Rows 0–1 keep the caller's order: where a grid vertex coincides with several handles the first one wins, as in the
 * reference. Rows 2 and 3 let the shader run the radial fields and the MLS rotation in loops of their own. Row 2 lists
 * the radial handles of `radials` (the fold-free steps give their own list: none, or the fields at their targets).
 */
export function packControlPoints(cps: readonly ControlPoint[], grid: GridInfo,
  radials: readonly ControlPoint[] = cps, minWidth = 1): PackedControlPoints {
  if (cps.length > MAX_HANDLES || radials.length > MAX_HANDLES) {
    throw new Error(`The view can deform with at most ${MAX_HANDLES} handles at once; there are ${cps.length}.`);
  }
  const width = Math.max(minWidth, cps.length, radials.length);
  const data = new Float32Array(width * CONTROL_POINT_ROWS * 4);
  let radialCount = 0, horizontalCount = 0;
  // reference.ts radialField: no field unless radius > 0 and strength ≠ 0.
  for (const c of radials) {
    if (c.kind !== 'radial' || !(c.radius > 0) || c.strength === 0) continue;
    const r2 = (2 * width + radialCount++) * 4;
    data[r2] = c.p[0]; data[r2 + 1] = c.p[1]; data[r2 + 2] = c.radius; data[r2 + 3] = c.strength;
  }
  cps.forEach((c, i) => {
    const r0 = i * 4, r1 = (width + i) * 4;
    const at = anchor(grid, c.p[0], c.p[1]);
    data[r0] = at.ox; data[r0 + 1] = at.oy; data[r0 + 2] = c.p[2]; data[r0 + 3] = 4 * at.col + KIND_CODE[c.kind];
    data[r1] = c.q[0] - c.p[0]; data[r1 + 1] = c.q[1] - c.p[1]; data[r1 + 2] = c.q[2] - c.p[2]; data[r1 + 3] = at.row;
    // reference.ts displacementAt: vertical handles take no part in the horizontal displacement.
    if (c.kind !== 'vertical') {
      const r3 = (3 * width + horizontalCount++) * 4;
      data[r3] = c.p[0]; data[r3 + 1] = c.p[1]; data[r3 + 2] = data[r1]; data[r3 + 3] = data[r1 + 1];
    }
  });
  return { width, count: cps.length, radialCount, horizontalCount, data };
}

export class GpuDeformation {
  /** Two alternating sets (increments read one and write the other) of textures, one texel per grid vertex:
   *  the displacement (dx, dy, dz, valid), the position (deformed x, y, z; original elevation), the state (weight
   *  sums and coincident handles, for increments) and, with the state, the MLS sums an MLS increment updates. */
  private readonly sets: [THREE.WebGLRenderTarget, THREE.WebGLRenderTarget];
  private current = 0;
  private readonly incrementMaterial: THREE.RawShaderMaterial;
  private readonly mlsIncrementMaterial: THREE.RawShaderMaterial;
  private readonly gatherSumsMaterial: THREE.RawShaderMaterial;
  /** MLS with state: the sums of a fresh evaluation, per vertex: the ones that depend on the positions only (L1, Wr,
   *  P) and the first U, A, C (shaders/mls.glsl); made on the first MLS evaluation. */
  private mlsSums: THREE.WebGLRenderTarget | null = null;
  /** The texture that holds the current U, A, C: mlsSums's after a fresh evaluation, a set's after an increment. */
  private sums: THREE.Texture | null = null;
  private deltas: THREE.DataTexture | null = null;
  /** What the textures show, to recognise an edit that only moved targets q. */
  private shown: { cps: ControlPoint[]; params: DeformationParams; stateful: boolean; unrepaired: boolean } | null = null;
  private increments = 0;
  /** Whether the deformation pass can also write the IDW state (it needs 8 render targets). */
  private readonly withState: boolean;
  /** The deformation pass's output: BLOCK_COLUMNS targets, texel b of target k = grid vertex (BLOCK_COLUMNS·b + k). */
  private readonly blocks: THREE.WebGLRenderTarget;
  private readonly gatherMaterial: THREE.RawShaderMaterial;
  readonly surface: THREE.WebGLRenderTarget;
  private readonly foldCounts: THREE.WebGLRenderTarget;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.OrthographicCamera(-1, 1, 1, -1, 0, 1);
  private readonly quad: THREE.Mesh;
  private readonly deformationMaterial: THREE.RawShaderMaterial;
  private readonly surfaceMaterial: THREE.RawShaderMaterial;
  private readonly foldMaterial: THREE.RawShaderMaterial;
  private readonly repairMaterial: THREE.RawShaderMaterial;
  private controlPoints: THREE.DataTexture | null = null;
  private readonly pixel = new Float32Array(4);
  /** Whether the displacement texture holds a deformation (false: no handles, all zero). */
  deformed = false;
  /** With params.preventFolds: the number of fold-free steps K the textures were made with (else null). */
  steps: number | null = null;

  constructor(private readonly renderer: THREE.WebGLRenderer, elevation: THREE.Texture, readonly grid: GridInfo) {
    const { width, height, transform: a } = grid;
    const max = renderer.capabilities.maxTextureSize;
    if (width > max || height > max) {
      throw new Error(`This DEM level is ${width}×${height}; the graphics card takes at most ${max} per side. Choose a coarser level.`);
    }
    const gl = renderer.getContext() as WebGL2RenderingContext;
    this.withState = gl.getParameter(gl.MAX_DRAW_BUFFERS) >= 2 * BLOCK_COLUMNS && gl.getParameter(gl.MAX_COLOR_ATTACHMENTS) >= 2 * BLOCK_COLUMNS;
    this.sets = [floatTarget(width, height, this.withState ? 4 : 3), floatTarget(width, height, this.withState ? 4 : 3)];
    this.blocks = floatTarget(Math.ceil(width / BLOCK_COLUMNS), height, (this.withState ? 2 : 1) * BLOCK_COLUMNS);
    this.surface = floatTarget(width, height);
    this.foldCounts = floatTarget(Math.ceil(width / FOLD_BLOCK), Math.ceil(height / FOLD_BLOCK));
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute([-1, -1, 0, 3, -1, 0, -1, 3, 0], 3));
    this.deformationMaterial = passMaterial(deformationFrag, {
      uElevation: { value: elevation }, uControlPoints: { value: null }, uCount: { value: 0 }, uRadialCount: { value: 0 }, uHorizontalCount: { value: 0 },
      uSize: { value: new THREE.Vector2(width, height) },
      uGridOrigin: { value: new THREE.Vector2(a[0], a[3]) }, uGridColAxis: { value: new THREE.Vector2(a[1], a[4]) },
      uGridRowAxis: { value: new THREE.Vector2(a[2], a[5]) }, uExponent: { value: 2 }, uMlsExponent: { value: 2 },
      uRadius: { value: 1 }, uPrevious: { value: null }, uFirstStep: { value: true },
    }, { WRITE_STATE: flag(this.withState), FOLD_FREE: '0', MLS_SUMS: '0' });
    this.incrementMaterial = passMaterial(incrementFrag, {
      uDisplacement: { value: null }, uPosition: { value: null }, uState: { value: null }, uDeltas: { value: null },
      uDeltaCount: { value: 0 }, uGridOrigin: { value: new THREE.Vector2(a[0], a[3]) },
      uGridColAxis: { value: new THREE.Vector2(a[1], a[4]) }, uGridRowAxis: { value: new THREE.Vector2(a[2], a[5]) },
      uExponent: { value: 2 }, uMlsExponent: { value: 2 }, uRadius: { value: 1 },
    }, {});
    this.mlsIncrementMaterial = passMaterial(mlsIncrementFrag, {
      uDisplacement: { value: null }, uPosition: { value: null }, uState: { value: null }, uSums: { value: null },
      uFixed: { value: null }, uControlPoints: { value: null }, uDeltas: { value: null },
      uDeltaCount: { value: 0 }, uGridOrigin: { value: new THREE.Vector2(a[0], a[3]) },
      uGridColAxis: { value: new THREE.Vector2(a[1], a[4]) }, uGridRowAxis: { value: new THREE.Vector2(a[2], a[5]) },
      uExponent: { value: 2 }, uMlsExponent: { value: 2 }, uRadius: { value: 1 },
    }, {});
    this.surfaceMaterial = passMaterial(surfaceFrag, {
      uPosition: { value: this.position }, uSize: { value: new THREE.Vector2(width, height) },
      uOrientation: { value: Math.sign(a[1] * a[5] - a[2] * a[4]) || 1 },
    }, {});
    this.gatherMaterial = passMaterial(gatherFrag, {
      ...Object.fromEntries(this.blocks.textures.slice(0, BLOCK_COLUMNS).map((t, k) => [`uBlock${k}`, { value: t }])),
      ...Object.fromEntries(this.blocks.textures.slice(BLOCK_COLUMNS).map((t, k) => [`uState${k}`, { value: t }])),
      uElevation: { value: elevation }, uGridOrigin: { value: new THREE.Vector2(a[0], a[3]) },
      uGridColAxis: { value: new THREE.Vector2(a[1], a[4]) }, uGridRowAxis: { value: new THREE.Vector2(a[2], a[5]) },
    }, { DEFORMED: '0', WITH_STATE: flag(this.withState), MLS_SUMS: '0' });
    this.gatherSumsMaterial = passMaterial(gatherFrag, { ...this.gatherMaterial.uniforms },
      { DEFORMED: '1', WITH_STATE: '1', MLS_SUMS: '1' });
    this.repairMaterial = passMaterial(repairFrag, {
      uPatch: { value: null }, uPatchOrigin: { value: new THREE.Vector2(0, 0) }, uElevation: { value: elevation },
      uGridOrigin: { value: new THREE.Vector2(a[0], a[3]) }, uGridColAxis: { value: new THREE.Vector2(a[1], a[4]) },
      uGridRowAxis: { value: new THREE.Vector2(a[2], a[5]) },
    }, { WITH_STATE: flag(this.withState) });
    this.foldMaterial = passMaterial(foldCountFrag, {
      uSurface: { value: this.surface.texture }, uSize: { value: new THREE.Vector2(width, height) },
    }, { BLOCK: String(FOLD_BLOCK) });
    this.quad = new THREE.Mesh(geometry, this.deformationMaterial);
    this.quad.frustumCulled = false;
    this.scene.add(this.quad);
    this.gather(false);
    this.runSurface();
  }

  /** Evaluates the deformation and the surface; returns once both textures are complete on the GPU. With
   *  `repair: false` (a drag step) Prevent folds shows the steps' result without the fold repair, which can take
   *  seconds; the next run with the repair (the release) then evaluates it again. */
  run(cps: readonly ControlPoint[], params: DeformationParams, opts: { repair?: boolean } = {}): void {
    const repair = opts.repair !== false;
    if (cps.length === 0) {
      this.deformed = false;
      this.steps = null;
      this.shown = null;
      this.gather(false);
      this.runSurface();
      return;
    }
    if (this.shows(cps, params) && !(repair && this.shown!.unrepaired)) return;
    const moved = this.movedTargets(cps, params);
    if (moved) this.increment(cps, moved, params);
    else if (params.preventFolds) this.evaluateFoldFree(cps, params, repair);
    else this.evaluate(cps, params);
    this.shown = {
      cps: cps.map((c) => ({ ...c, p: [...c.p], q: [...c.q] })), params: { ...params },
      stateful: this.withState && !params.preventFolds, unrepaired: params.preventFolds === true && !repair,
    };
    this.deformed = true;
    this.runSurface();
  }

  /** Whether the textures already show exactly this deformation. */
  private shows(cps: readonly ControlPoint[], params: DeformationParams): boolean {
    const s = this.shown;
    if (!s || cps.length !== s.cps.length) return false;
    const p0 = s.params;
    if (p0.method !== params.method || p0.exponent !== params.exponent || p0.alpha !== params.alpha || p0.influenceRadius !== params.influenceRadius
      || !p0.preventFolds !== !params.preventFolds) return false;
    return cps.every((a, i) => {
      const b = s.cps[i];
      return a.kind === b.kind && a.radius === b.radius && a.strength === b.strength && a.p.every((x, k) => x === b.p[k]) && a.q.every((x, k) => x === b.q[k]);
    });
  }

  /** The indices of the handles whose target alone moved since the textures were made, if that is all that changed
   *  and an increment can follow it (with state, not too many). */
  private movedTargets(cps: readonly ControlPoint[], params: DeformationParams): number[] | null {
    const s = this.shown;
    if (!s || !s.stateful || this.increments >= MAX_INCREMENTS || cps.length !== s.cps.length) return null;
    const p0 = s.params;
    if (params.preventFolds || p0.method !== params.method || p0.exponent !== params.exponent
      || p0.alpha !== params.alpha || p0.influenceRadius !== params.influenceRadius || !!p0.preventFolds) return null;
    const moved: number[] = [];
    for (let i = 0; i < cps.length; i++) {
      const a = cps[i], b = s.cps[i];
      if (a.kind !== b.kind || a.radius !== b.radius || a.strength !== b.strength || a.p.some((x, k) => x !== b.p[k])) return null;
      if (a.q.some((x, k) => x !== b.q[k])) moved.push(i);
    }
    return moved.length > 0 && moved.length <= MAX_MOVED ? moved : null;
  }

  /** IDW: d += Σ wⱼΔuⱼ/Σw for the moved handles (shaders/increment.frag.glsl); MLS: the sums U, A, C updated and the
   *  rigid fit formed again (shaders/mls-increment.frag.glsl); into the other texture set. */
  private increment(cps: readonly ControlPoint[], moved: number[], params: DeformationParams): void {
    const prev = this.shown!.cps;
    const mls = params.method === 'mls';
    const data = new Float32Array(MAX_MOVED * 3 * 4);
    // The index of each handle in row 3 of the control points (the non-vertical ones), −1 for a vertical one.
    const horizontal: number[] = [];
    let h = 0;
    for (const c of cps) horizontal.push(c.kind === 'vertical' ? -1 : h++);
    moved.forEach((i, j) => {
      const c = cps[i], r0 = j * 4, r1 = (MAX_MOVED + j) * 4, r2 = (2 * MAX_MOVED + j) * 4;
      // The position anchored to the grid, as in the control-point texture (packControlPoints).
      const at = anchor(this.grid, c.p[0], c.p[1]);
      data[r0] = at.ox; data[r0 + 1] = at.oy; data[r0 + 2] = c.p[2]; data[r0 + 3] = 4 * at.col + KIND_CODE[c.kind];
      // Δu = Δq, in float64 before rounding.
      for (let k = 0; k < 3; k++) data[r1 + k] = c.q[k] - prev[i].q[k];
      data[r1 + 3] = i;
      data[r2] = at.row;
      data[r2 + 1] = horizontal[i];
    });
    if (!this.deltas) {
      this.deltas = new THREE.DataTexture(data, MAX_MOVED, 3, THREE.RGBAFormat, THREE.FloatType);
      this.deltas.minFilter = this.deltas.magFilter = THREE.NearestFilter;
    } else {
      (this.deltas.image.data as Float32Array).set(data);
    }
    this.deltas.needsUpdate = true;
    const m = mls ? this.mlsIncrementMaterial : this.incrementMaterial;
    this.setWeightDefines(m, params);
    const from = this.sets[this.current];
    const u = m.uniforms;
    u.uDisplacement.value = from.textures[0];
    u.uPosition.value = from.textures[1];
    u.uState.value = from.textures[2];
    // The first step since a full evaluation, unless prepareIncrements ran at the press: the sums of the targets that
    // evaluation had.
    if (mls && !this.sums) this.buildMlsSums();
    if (mls) {
      // Row 3 gives the strongest handle's position and its u now.
      this.uploadControlPoints(cps);
      u.uControlPoints.value = this.controlPoints;
      u.uSums.value = this.sums;
      u.uFixed.value = this.mlsSums!.textures[0];
    }
    u.uDeltas.value = this.deltas;
    u.uDeltaCount.value = moved.length;
    u.uExponent.value = params.exponent;
    u.uMlsExponent.value = 2 * params.alpha;
    u.uRadius.value = params.influenceRadius ?? 1;
    this.current = 1 - this.current;
    this.draw(m, this.sets[this.current]);
    if (mls) this.sums = this.sets[this.current].textures[3];
    this.increments++;
  }

  private setWeightDefines(m: THREE.RawShaderMaterial, params: DeformationParams, extra: Record<string, string> = {}): void {
    const defines: Record<string, string> = {
      METHOD_MLS: flag(params.method === 'mls'), HAS_INFLUENCE_RADIUS: flag(params.influenceRadius !== null),
      EXPONENT_IS_TWO: flag(params.exponent === 2), MLS_EXPONENT_IS_TWO: flag(2 * params.alpha === 2), ...extra,
    };
    if (Object.entries(defines).some(([k, v]) => m.defines[k] !== v)) {
      Object.assign(m.defines, defines);
      m.needsUpdate = true;
    }
  }

  /** The whole deformation afresh: deformation pass into the blocks, gathered into the current texture set. */
  private evaluate(cps: readonly ControlPoint[], params: DeformationParams): void {
    this.steps = null;
    this.setDeformationUniforms(this.uploadControlPoints(cps), params, false);
    this.draw(this.deformationMaterial, this.blocks);
    this.gather(true);
    // The MLS sums wait for the first drag step (increment): most full evaluations (a handle added, a parameter
    // changed, a project opened) are not followed by one, and the sums pass costs as much as the evaluation.
    this.sums = null;
    this.increments = 0;
  }

  /** What the next drag step's increment needs, built now if it is not there (the MLS sums of the textures shown; IDW
   *  keeps its state with every evaluation). For a press on a handle: the press then pays, not the first move. */
  prepareIncrements(): void {
    const s = this.shown;
    if (s?.stateful && s.params.method === 'mls' && !this.sums) this.buildMlsSums();
  }

  private buildMlsSums(): void {
    const shown = this.shown!;
    this.setDeformationUniforms(this.uploadControlPoints(shown.cps), shown.params, false);
    this.evaluateMlsSums(shown.params);
  }

  /** MLS with state: the deformation pass again as its MLS_SUMS variant, gathered into mlsSums, for the increments
   *  of a drag (the control points uploaded are the ones the textures show). */
  private evaluateMlsSums(params: DeformationParams): void {
    const { width, height } = this.grid;
    this.mlsSums ??= floatTarget(width, height, 2);
    const m = this.deformationMaterial;
    this.setWeightDefines(m, params, { FOLD_FREE: '0', MLS_SUMS: '1' });
    this.draw(m, this.blocks);
    this.draw(this.gatherSumsMaterial, this.mlsSums);
    this.sums = this.mlsSums.textures[1];
  }

  /**
   * The fold-free composition (docs/deformation.md §7): K passes of the deformation shader (FOLD_FREE), each reading
   * the previous one's displacement from one texture set and writing the next into the other. K is searched as the
   * core's grid evaluators search it (FoldFreeSearch, src/core/deformation/step-search.ts): the GPU counts the folded
   * cells per block, and the doubled steps are checked on the CPU on the blocks that fold (foldedCellsInBlocks, float64,
   * from the grid's elevations). The result with the fewest folded cells is kept (evaluated again if it was not the
   * last).
   */
  private evaluateFoldFree(cps: readonly ControlPoint[], params: DeformationParams, repair: boolean): void {
    const search = new FoldFreeSearch(cps, params);
    let last = 0;
    for (let K = search.first; K > 0;) {
      this.runSteps(cps, params, K);
      last = K;
      this.runSurface();
      const proposal = search.record(K, this.foldCount());
      if (!proposal) break;
      const blocks = this.foldedBlocksToCheck();
      K = search.confirm(proposal, blocks && this.grid.elevations
        ? foldedCellsInBlocks({ ...this.grid, elevations: this.grid.elevations }, blocks, cps, params, proposal.next) : null);
    }
    if (search.best !== last) this.runSteps(cps, params, search.best);
    this.repaired = false;
    if (repair && search.bestFolds > 0 && this.grid.elevations) {
      // The fold repair (src/core/deformation/fold-repair.ts), as deformGrid applies it: the patches come from the
      // core, in float64, from the folded blocks; a second round where a sliver at a patch's edge still tips.
      if (search.best !== last) { this.runSurface(); this.foldCount(); }
      const budget = { left: REPAIR_BUDGET };
      for (let round = 0; round < 3; round++) {
        const blocks = this.foldedBlocksCore();
        if (blocks.length === 0) break;
        if (!this.writeRepairs(cps, params, search.best, blocks, budget)) break;
        this.repaired = true;
        this.runSurface();
        this.foldCount();
      }
    }
    this.steps = search.best;
    this.increments = 0;
  }

  /** With params.preventFolds: whether the fold repair changed the steps' result (it folded). */
  repaired = false;

  /** The fold repair's patches for the given folded blocks, written into the current texture set; false when there
   *  were none (the repair could not pay within its budget). */
  private writeRepairs(cps: readonly ControlPoint[], params: DeformationParams, K: number, blocks: readonly number[],
    budget: RepairBudget): boolean {
    const grid = { ...this.grid, elevations: this.grid.elevations! }, a = grid.transform, target = this.sets[this.current];
    const m = this.repairMaterial;
    const patches = foldRepairs(grid, cps, params, K, blocks, budget);
    for (const p of patches) {
      const data = new Float32Array(p.width * p.height * 4);
      for (let r = 0; r < p.height; r++) {
        for (let c = 0; c < p.width; c++) {
          const i = r * p.width + c, col = p.col0 + c, row = p.row0 + r, z = grid.elevations[row * grid.width + col];
          if (z !== z || p.dx[i] !== p.dx[i]) continue;
          const v: [number, number, number] = [a[0] + col * a[1] + row * a[2], a[3] + col * a[4] + row * a[5], z];
          data.set([p.dx[i], p.dy[i], verticalDisplacement(v, cps, params), 1], 4 * i);
        }
      }
      const tex = new THREE.DataTexture(data, p.width, p.height, THREE.RGBAFormat, THREE.FloatType);
      tex.minFilter = tex.magFilter = THREE.NearestFilter;
      tex.needsUpdate = true;
      m.uniforms.uPatch.value = tex;
      (m.uniforms.uPatchOrigin.value as THREE.Vector2).set(p.col0, p.row0);
      // Only the patch's rectangle: the rest of the set keeps the steps' result (the shader reads none of it).
      target.scissor.set(p.col0, p.row0, p.width, p.height);
      target.scissorTest = true;
      this.draw(m, target);
      target.scissorTest = false;
      tex.dispose();
    }
    return patches.length > 0;
  }

  /** The blocks of the last fold count with a folded cell, numbered as the core numbers them (⌈(width − 1)/FOLD_BLOCK⌉
   *  per row, where the GPU's block texture has ⌈width/FOLD_BLOCK⌉), or null when they are too many to check. */
  private foldedBlocksToCheck(): readonly number[] | null {
    return this.foldBlocks ? blocksToCheck(this.foldedBlocksCore(), this.grid.width, this.grid.height) : null;
  }

  /** The blocks of the last fold count with a folded cell, numbered as the core numbers them. */
  private foldedBlocksCore(): number[] {
    const f = this.foldBlocks;
    if (!f) return [];
    const { width } = this.grid, bw = Math.ceil(Math.max(width - 1, 0) / FOLD_BLOCK), out: number[] = [];
    for (let i = 0; i < f.counts.length; i++) {
      if (!(f.counts[i] > 0)) continue;
      const bc = i % f.width, br = (i - bc) / f.width;
      if (bc < bw) out.push(br * bw + bc);
    }
    return out;
  }

  /** K fold-free steps; the result lands in the current texture set. */
  private runSteps(cps: readonly ControlPoint[], params: DeformationParams, K: number): void {
    // The radial fields follow the last step, each centred where the steps took it (its target).
    const radials = foldFreeRadials(cps);
    for (let k = 0; k < K; k++) {
      let handles: ControlPoint[] = foldFreeStep(cps, k, K);
      if (k === 0) {
        // The first step also computes dz, the ordinary one: every handle, in the caller's order, with its own δz
        // (the step's handles are the non-vertical ones, in that order, as point handles at p).
        let j = 0;
        handles = cps.map((c) => {
          if (c.kind === 'vertical') return c;
          const h = handles[j++];
          return { ...h, q: [h.q[0], h.q[1], c.q[2]] };
        });
      }
      // One texture width for all steps (the first step has the most handles), so the texture is only rewritten.
      this.setDeformationUniforms(this.uploadControlPoints(handles, k === K - 1 ? radials : [], cps.length), params, true);
      const u = this.deformationMaterial.uniforms;
      u.uFirstStep.value = k === 0;
      u.uPrevious.value = this.sets[this.current].textures[0];
      this.draw(this.deformationMaterial, this.blocks);
      this.current = 1 - this.current;
      this.gather(true);
    }
  }

  private setDeformationUniforms(packed: PackedControlPoints, params: DeformationParams, foldFree: boolean): void {
    const m = this.deformationMaterial;
    const R = params.influenceRadius;
    this.setWeightDefines(m, params, { FOLD_FREE: flag(foldFree), MLS_SUMS: '0' });
    const u = m.uniforms;
    u.uCount.value = packed.count;
    u.uRadialCount.value = packed.radialCount;
    u.uHorizontalCount.value = packed.horizontalCount;
    u.uExponent.value = params.exponent;
    u.uMlsExponent.value = 2 * params.alpha;
    // The weights are normalised in the shader (shaders/weights.glsl); the implicit counterweight R^−e is the weight
    // of level 0 there (base 1 in R-scaled units), so it needs no uniform.
    u.uRadius.value = R ?? 1;
  }

  /** The whole displacement texture, RGBA per grid vertex, row-major (row 0 first). */
  readDisplacement(): Float32Array {
    const { width, height } = this.grid;
    const out = new Float32Array(width * height * 4);
    if (this.deformed) this.renderer.readRenderTargetPixels(this.sets[this.current], 0, 0, width, height, out, undefined, 0);
    return out;
  }

  /** Number of folded grid cells, summed on the GPU per block. */
  countFolds(): number {
    if (!this.deformed) { this.foldBlocks = null; return 0; }
    return this.foldCount();
  }

  /** The fold count pass over the current surface texture, read back. */
  private foldCount(): number {
    const t = this.foldCounts;
    this.draw(this.foldMaterial, t);
    const sums = new Float32Array(t.width * t.height * 4);
    this.renderer.readRenderTargetPixels(t, 0, 0, t.width, t.height, sums);
    let n = 0;
    const blocks = new Float32Array(t.width * t.height);
    for (let i = 0; i < sums.length; i += 4) { n += sums[i]; blocks[i / 4] = sums[i]; }
    this.foldBlocks = { counts: blocks, width: t.width, height: t.height, block: FOLD_BLOCK };
    return n;
  }

  /** The folded cells per block of the last fold count (null before one, or undeformed). */
  foldBlocks: { counts: Float32Array; width: number; height: number; block: number } | null = null;

  dispose(): void {
    for (const t of this.sets) t.dispose();
    this.deltas?.dispose();
    this.incrementMaterial.dispose();
    this.mlsIncrementMaterial.dispose();
    this.gatherSumsMaterial.dispose();
    this.mlsSums?.dispose();
    this.blocks.dispose();
    this.gatherMaterial.dispose();
    this.surface.dispose();
    this.foldCounts.dispose();
    this.controlPoints?.dispose();
    this.quad.geometry.dispose();
    this.deformationMaterial.dispose();
    this.surfaceMaterial.dispose();
    this.foldMaterial.dispose();
    this.repairMaterial.dispose();
  }

  /** The displacement texture: dx, dy, dz, 1 per grid vertex (0, 0, 0, 0 where the DEM has no data). */
  get displacement(): THREE.Texture { return this.sets[this.current].textures[0]; }
  /** The deformed positions: x, y, z in model space and the original elevation (below NODATA_LIMIT: no data). */
  get position(): THREE.Texture { return this.sets[this.current].textures[1]; }

  /** Interleaves the deformation pass's blocks (or zeros) into the current texture set. */
  private gather(deformed: boolean): void {
    const g = this.gatherMaterial;
    const d = flag(deformed);
    if (g.defines.DEFORMED !== d) { g.defines.DEFORMED = d; g.needsUpdate = true; }
    this.draw(g, this.sets[this.current]);
  }

  /** Normals and fold flags of the current positions; waits for all passes. */
  private runSurface(): void {
    this.surfaceMaterial.uniforms.uPosition.value = this.position;
    this.draw(this.surfaceMaterial, this.surface);
    // Reading one texel waits for the passes to finish (gl.finish does not, on SwiftShader).
    this.renderer.readRenderTargetPixels(this.surface, 0, 0, 1, 1, this.pixel);
  }

  private uploadControlPoints(cps: readonly ControlPoint[], radials: readonly ControlPoint[] = cps, minWidth = 1): PackedControlPoints {
    const packed = packControlPoints(cps, this.grid, radials, minWidth);
    let t = this.controlPoints;
    if (!t || t.image.width !== packed.width) {
      t?.dispose();
      t = new THREE.DataTexture(packed.data, packed.width, CONTROL_POINT_ROWS, THREE.RGBAFormat, THREE.FloatType);
      t.minFilter = t.magFilter = THREE.NearestFilter;
      this.controlPoints = t;
      this.deformationMaterial.uniforms.uControlPoints.value = t;
    } else {
      (t.image.data as Float32Array).set(packed.data);
    }
    t.needsUpdate = true;
    return packed;
  }

  private draw(material: THREE.Material, target: THREE.WebGLRenderTarget): void {
    const r = this.renderer;
    const previous = r.getRenderTarget();
    const scissor = r.getScissorTest();
    this.quad.material = material;
    r.setRenderTarget(target);
    // A target with its own scissor (a repair patch) keeps it; setRenderTarget has applied it.
    if (!target.scissorTest) r.setScissorTest(false);
    r.render(this.scene, this.camera);
    r.setRenderTarget(previous);
    r.setScissorTest(scissor);
  }
}
