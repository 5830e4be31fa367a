/**
 * The GPU passes that run once per edit: the deformation (control-point texture → displacement texture), the surface
 * (displacement → normals and fold flags) and the fold count (fold flags → a small texture of per-block sums).
 * Each is a full-screen triangle drawn into a float render target with one texel per grid vertex.
 */
import * as THREE from 'three';
import type { ControlPoint } from '../core/handle';
import type { DeformationParams } from '../core/deformation/params';
import { implicitCounterweight } from '../core/deformation/reference';
import type { GridTransform } from '../core/model-space';
import { CONTROL_POINT_ROWS, type PackedControlPoints, packControlPoints } from './control-points';
import { flag, sharedDefines } from './glsl';
import fullscreenVert from '../../shaders/fullscreen.vert.glsl?raw';
import deformationFrag from '../../shaders/deformation.frag.glsl?raw';
import surfaceFrag from '../../shaders/surface.frag.glsl?raw';
import foldCountFrag from '../../shaders/foldcount.frag.glsl?raw';
import gatherFrag from '../../shaders/gather.frag.glsl?raw';

/** Grid vertices per fragment of the deformation pass (one per render target; WebGL2 guarantees 4). */
const BLOCK_COLUMNS = 4;

/** Cells per side summed by one fragment of the fold count pass. */
const FOLD_BLOCK = 16;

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
}

export class GpuDeformation {
  /** Two targets: the displacement texture (dx, dy, dz, valid) and the position texture (deformed x, y, z; original
   *  elevation), one texel per grid vertex. */
  private readonly vertices: THREE.WebGLRenderTarget;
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
  private controlPoints: THREE.DataTexture | null = null;
  private readonly pixel = new Float32Array(4);
  /** Whether the displacement texture holds a deformation (false: no handles, all zero). */
  deformed = false;

  constructor(private readonly renderer: THREE.WebGLRenderer, elevation: THREE.Texture, readonly grid: GridInfo) {
    const { width, height, transform: a } = grid;
    const max = renderer.capabilities.maxTextureSize;
    if (width > max || height > max) {
      throw new Error(`This DEM level is ${width}×${height}; the graphics card takes at most ${max} per side. Choose a coarser level.`);
    }
    this.vertices = floatTarget(width, height, 2);
    this.blocks = floatTarget(Math.ceil(width / BLOCK_COLUMNS), height, BLOCK_COLUMNS);
    this.surface = floatTarget(width, height);
    this.foldCounts = floatTarget(Math.ceil(width / FOLD_BLOCK), Math.ceil(height / FOLD_BLOCK));
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute([-1, -1, 0, 3, -1, 0, -1, 3, 0], 3));
    this.deformationMaterial = passMaterial(deformationFrag, {
      uElevation: { value: elevation }, uControlPoints: { value: null }, uCount: { value: 0 }, uRadialCount: { value: 0 }, uHorizontalCount: { value: 0 },
      uSize: { value: new THREE.Vector2(width, height) },
      uGridOrigin: { value: new THREE.Vector2(a[0], a[3]) }, uGridColAxis: { value: new THREE.Vector2(a[1], a[4]) },
      uGridRowAxis: { value: new THREE.Vector2(a[2], a[5]) }, uExponent: { value: 2 }, uMlsExponent: { value: 2 },
      uRadius: { value: 1 }, uCounterweight: { value: 0 }, uMlsCounterweight: { value: 0 },
    }, {});
    this.surfaceMaterial = passMaterial(surfaceFrag, {
      uPosition: { value: this.position }, uSize: { value: new THREE.Vector2(width, height) },
      uOrientation: { value: Math.sign(a[1] * a[5] - a[2] * a[4]) || 1 },
    }, {});
    this.gatherMaterial = passMaterial(gatherFrag, {
      ...Object.fromEntries(this.blocks.textures.map((t, k) => [`uBlock${k}`, { value: t }])),
      uElevation: { value: elevation }, uGridOrigin: { value: new THREE.Vector2(a[0], a[3]) },
      uGridColAxis: { value: new THREE.Vector2(a[1], a[4]) }, uGridRowAxis: { value: new THREE.Vector2(a[2], a[5]) },
    }, { DEFORMED: '0' });
    this.foldMaterial = passMaterial(foldCountFrag, {
      uSurface: { value: this.surface.texture }, uSize: { value: new THREE.Vector2(width, height) },
    }, { BLOCK: String(FOLD_BLOCK) });
    this.quad = new THREE.Mesh(geometry, this.deformationMaterial);
    this.quad.frustumCulled = false;
    this.scene.add(this.quad);
    this.runSurface(false);
  }

  /** Evaluates the deformation and the surface; returns once both textures are complete on the GPU. */
  run(cps: readonly ControlPoint[], params: DeformationParams): void {
    if (cps.length === 0) {
      this.deformed = false;
      this.runSurface(false);
      return;
    }
    const packed = this.uploadControlPoints(cps);
    const m = this.deformationMaterial;
    const R = params.influenceRadius;
    const mlsExponent = 2 * params.alpha;
    const defines = {
      METHOD_MLS: flag(params.method === 'mls'), HAS_INFLUENCE_RADIUS: flag(R !== null),
      EXPONENT_IS_TWO: flag(params.exponent === 2), MLS_EXPONENT_IS_TWO: flag(mlsExponent === 2),
    };
    if (Object.entries(defines).some(([k, v]) => m.defines[k] !== v)) {
      Object.assign(m.defines, defines);
      m.needsUpdate = true;
    }
    const u = m.uniforms;
    u.uCount.value = packed.count;
    u.uRadialCount.value = packed.radialCount;
    u.uHorizontalCount.value = packed.horizontalCount;
    u.uExponent.value = params.exponent;
    u.uMlsExponent.value = mlsExponent;
    u.uRadius.value = R ?? 1;
    // The shader scales all weights by Rᵉ (see reach() there), so the counterweights too.
    const scale = (e: number) => (R === null ? 1 : Math.pow(R, e));
    u.uCounterweight.value = implicitCounterweight(params.exponent, R) * scale(params.exponent);
    u.uMlsCounterweight.value = implicitCounterweight(mlsExponent, R) * scale(mlsExponent);
    this.draw(m, this.blocks);
    this.deformed = true;
    this.runSurface(true);
  }

  /** The whole displacement texture, RGBA per grid vertex, row-major (row 0 first). */
  readDisplacement(): Float32Array {
    const { width, height } = this.grid;
    const out = new Float32Array(width * height * 4);
    if (this.deformed) this.renderer.readRenderTargetPixels(this.vertices, 0, 0, width, height, out, undefined, 0);
    return out;
  }

  /** Number of folded grid cells, summed on the GPU per block. */
  countFolds(): number {
    if (!this.deformed) return 0;
    const t = this.foldCounts;
    this.draw(this.foldMaterial, t);
    const sums = new Float32Array(t.width * t.height * 4);
    this.renderer.readRenderTargetPixels(t, 0, 0, t.width, t.height, sums);
    let n = 0;
    for (let i = 0; i < sums.length; i += 4) n += sums[i];
    return n;
  }

  dispose(): void {
    this.vertices.dispose();
    this.blocks.dispose();
    this.gatherMaterial.dispose();
    this.surface.dispose();
    this.foldCounts.dispose();
    this.controlPoints?.dispose();
    this.quad.geometry.dispose();
    this.deformationMaterial.dispose();
    this.surfaceMaterial.dispose();
    this.foldMaterial.dispose();
  }

  /** The displacement texture: dx, dy, dz, 1 per grid vertex (0, 0, 0, 0 where the DEM has no data). */
  get displacement(): THREE.Texture { return this.vertices.textures[0]; }
  /** The deformed positions: x, y, z in model space and the original elevation (below NODATA_LIMIT: no data). */
  get position(): THREE.Texture { return this.vertices.textures[1]; }

  /** Interleaves the deformation (or zeros) into the displacement and position textures, then the surface. */
  private runSurface(deformed: boolean): void {
    const g = this.gatherMaterial;
    const d = flag(deformed);
    if (g.defines.DEFORMED !== d) { g.defines.DEFORMED = d; g.needsUpdate = true; }
    this.draw(g, this.vertices);
    this.draw(this.surfaceMaterial, this.surface);
    // Reading one texel waits for the passes to finish (gl.finish does not, on SwiftShader).
    this.renderer.readRenderTargetPixels(this.surface, 0, 0, 1, 1, this.pixel);
  }

  private uploadControlPoints(cps: readonly ControlPoint[]): PackedControlPoints {
    const packed = packControlPoints(cps);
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
    r.setScissorTest(false);
    r.render(this.scene, this.camera);
    r.setRenderTarget(previous);
    r.setScissorTest(scissor);
  }
}
