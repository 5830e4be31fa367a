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

export class TerrainMesh {
  readonly group = new THREE.Group();
  readonly material: THREE.RawShaderMaterial;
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
    // Counter-clockwise seen from above in three.js: with a north-up grid (rows run south) the determinant is negative.
    const flipWinding = a[1] * a[5] - a[2] * a[4] < 0;
    for (let r0 = 0; r0 < o.height - 1; r0 += TILE - 1) {
      for (let c0 = 0; c0 < o.width - 1; c0 += TILE - 1) {
        const cols = Math.min(TILE, o.width - c0), rows = Math.min(TILE, o.height - r0);
        const mesh = new THREE.Mesh(tileGeometry(c0, r0, cols, rows, flipWinding), this.material);
        // The shader moves the vertices, so three.js cannot know the tile's bounds.
        mesh.frustumCulled = false;
        mesh.name = `terrain-tile-${c0}-${r0}`;
        this.group.add(mesh);
      }
    }
    this.vertexCount = o.width * o.height;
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
  }

  private setDefine(name: string, on: boolean): void {
    const v = flag(on);
    if (this.material.defines[name] !== v) {
      this.material.defines[name] = v;
      this.material.needsUpdate = true;
    }
  }
}
