/**
 * The terrain mesh: the grid cut into tiles of at most TILE×TILE vertices that share their border rows, so each tile
 * indexes with 16 bits. A vertex holds only its grid (col, row); the vertex shader fetches the rest (shaders/terrain.*).
 * Cells are split into the triangles (A, B, C), (B, D, C) with A = (c, r), B = (c+1, r), C = (c, r+1), D = (c+1, r+1),
 * the same triangulation the picking and the fold flags use.
 */
import * as THREE from 'three';
import type { GridTransform } from '../core/model-space';
import { flag, sharedDefines } from './glsl';
import terrainVert from '../../shaders/terrain.vert.glsl?raw';
import terrainFrag from '../../shaders/terrain.frag.glsl?raw';
import mapOverlayFrag from '../../shaders/map-overlay.frag.glsl?raw';
import { MAP_LAYER } from './vector-overlay';

export const TILE = 256;

/** Unit vector towards the sun in model space: the cartographic convention, azimuth 315° (north-west), altitude 45°. */
function lightDirection(): THREE.Vector3 {
  const az = (315 * Math.PI) / 180, alt = (45 * Math.PI) / 180;
  return new THREE.Vector3(Math.sin(az) * Math.cos(alt), Math.cos(az) * Math.cos(alt), Math.sin(alt));
}

function tileGeometry(c0: number, r0: number, cols: number, rows: number, flipWinding: boolean): THREE.BufferGeometry {
  const grid = new Float32Array(cols * rows * 2);
  for (let r = 0; r < rows; r++) {
    for (let c = 0; c < cols; c++) {
      const i = (r * cols + c) * 2;
      grid[i] = c0 + c; grid[i + 1] = r0 + r;
    }
  }
  const index = new Uint16Array((cols - 1) * (rows - 1) * 6);
  let k = 0;
  for (let r = 0; r < rows - 1; r++) {
    for (let c = 0; c < cols - 1; c++) {
      const a = r * cols + c, b = a + 1, cc = a + cols, d = cc + 1;
      if (flipWinding) { index.set([a, cc, b, b, cc, d], k); } else { index.set([a, b, cc, b, d, cc], k); }
      k += 6;
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('grid', new THREE.BufferAttribute(grid, 2));
  g.setIndex(new THREE.BufferAttribute(index, 1));
  return g;
}

export interface TerrainMeshOptions {
  width: number;
  height: number;
  transform: GridTransform;
  /** The per-edit passes' outputs (GpuDeformation.position, .surface.texture). */
  position: THREE.Texture;
  surface: THREE.Texture;
  /** The original elevations (R32F, NODATA_ELEVATION where there is no data), for "Show original". */
  elevation: THREE.Texture;
  elevationRange: { min: number; max: number };
}

/** A contour interval of 1, 2 or 5 × 10ⁿ m giving about 25 contours over the DEM's relief. */
export function contourInterval(range: { min: number; max: number }): number {
  const raw = Math.max(range.max - range.min, 1) / 25;
  const p = 10 ** Math.floor(Math.log10(raw));
  return [1, 2, 5, 10].map((k) => k * p).find((s) => s >= raw) ?? 10 * p;
}

export class TerrainMesh {
  readonly group = new THREE.Group();
  readonly material: THREE.RawShaderMaterial;
  /** Drawn in the map view only (MAP_LAYER), over the terrain: the original's contours and the folded cells, each
   *  as its own pass of the same tiles (shaders/map-overlay.frag.glsl), so neither is hidden by the terrain that
   *  covers it. */
  private readonly contours: THREE.RawShaderMaterial;
  private readonly folds: THREE.RawShaderMaterial;
  readonly vertexCount: number;

  constructor(o: TerrainMeshOptions) {
    const a = o.transform;
    this.material = new THREE.RawShaderMaterial({
      glslVersion: THREE.GLSL3,
      vertexShader: terrainVert,
      fragmentShader: terrainFrag,
      side: THREE.DoubleSide,
      defines: { ...sharedDefines(), HAS_DRAPE: '0', SHOW_FOLDS: '0' },
      uniforms: {
        uPosition: { value: o.position },
        uSurface: { value: o.surface },
        uDrape: { value: null },
        uGridSize: { value: new THREE.Vector2(o.width, o.height) },
        uExaggeration: { value: 1 },
        uElevationFloor: { value: o.elevationRange.min },
        uElevationRange: { value: new THREE.Vector2(o.elevationRange.min, o.elevationRange.max) },
        uLight: { value: lightDirection() },
        uOriginal: { value: 0 },
        uElevation: { value: o.elevation },
        uGridX: { value: new THREE.Vector3(a[0], a[1], a[2]) },
        uGridY: { value: new THREE.Vector3(a[3], a[4], a[5]) },
        uOrientation: { value: Math.sign(a[1] * a[5] - a[2] * a[4]) || 1 },
      },
    });
    const overlay = (mode: 'CONTOURS' | 'FOLDS', original: boolean) => new THREE.RawShaderMaterial({
      glslVersion: THREE.GLSL3,
      vertexShader: terrainVert,
      fragmentShader: mapOverlayFrag,
      side: THREE.DoubleSide,
      transparent: true,
      depthTest: false,
      depthWrite: false,
      defines: { ...sharedDefines(), MODE_CONTOURS: flag(mode === 'CONTOURS'), MODE_FOLDS: flag(mode === 'FOLDS') },
      // The same uniform objects as the terrain's (exaggeration, bending, textures follow it), but its own uOriginal.
      uniforms: { ...this.material.uniforms, uOriginal: { value: original ? 1 : 0 }, uContourInterval: { value: contourInterval(o.elevationRange) } },
    });
    this.contours = overlay('CONTOURS', true);
    this.folds = overlay('FOLDS', false);
    // Counter-clockwise seen from above in three.js: with a north-up grid (rows run south) the determinant is negative.
    const flipWinding = a[1] * a[5] - a[2] * a[4] < 0;
    for (let r0 = 0; r0 < o.height - 1; r0 += TILE - 1) {
      for (let c0 = 0; c0 < o.width - 1; c0 += TILE - 1) {
        const cols = Math.min(TILE, o.width - c0), rows = Math.min(TILE, o.height - r0);
        const geometry = tileGeometry(c0, r0, cols, rows, flipWinding);
        const mesh = new THREE.Mesh(geometry, this.material);
        // The shader moves the vertices, so three.js cannot know the tile's bounds.
        mesh.frustumCulled = false;
        mesh.name = `terrain-tile-${c0}-${r0}`;
        this.group.add(mesh);
        for (const [m, order] of [[this.contours, 3], [this.folds, 4]] as const) {
          const pass = new THREE.Mesh(geometry, m);
          pass.frustumCulled = false;
          pass.layers.set(MAP_LAYER);
          pass.renderOrder = order;
          pass.visible = false;
          pass.userData.overlay = m === this.contours ? 'contours' : 'folds';
          this.group.add(pass);
        }
      }
    }
    this.vertexCount = o.width * o.height;
  }

  /** Uniforms the terrain shares with others (progressive bending's): the map overlays get the same objects. */
  shareUniforms(u: Record<string, THREE.IUniform>): void {
    Object.assign(this.material.uniforms, u);
    Object.assign(this.contours.uniforms, u);
    Object.assign(this.folds.uniforms, u);
  }

  /** In the map view: the original terrain's contours, and the folded cells drawn over whatever covers them. */
  setMapOverlays(o: { contours: boolean; folds: boolean }): void {
    for (const m of this.group.children) {
      if (m.userData.overlay) m.visible = m.userData.overlay === 'contours' ? o.contours : o.folds;
    }
  }

  /** The position texture changes between the two sets the increments alternate. */
  setPosition(t: THREE.Texture): void { this.material.uniforms.uPosition.value = t; }
  setShowFolds(show: boolean): void { this.setDefine('SHOW_FOLDS', show); }
  setExaggeration(e: number): void { this.material.uniforms.uExaggeration.value = e; }
  /** Draws the terrain as it was before the deformation (true) or deformed (false). */
  setOriginal(on: boolean): void { this.material.uniforms.uOriginal.value = on ? 1 : 0; }

  setDrape(t: THREE.Texture | null): void {
    this.material.uniforms.uDrape.value = t;
    this.setDefine('HAS_DRAPE', t !== null);
  }

  dispose(): void {
    for (const m of this.group.children) (m as THREE.Mesh).geometry.dispose();
    this.group.clear();
    this.material.dispose();
    this.contours.dispose();
    this.folds.dispose();
  }

  private setDefine(name: string, on: boolean): void {
    const v = flag(on);
    if (this.material.defines[name] !== v) {
      this.material.defines[name] = v;
      this.material.needsUpdate = true;
    }
  }
}
