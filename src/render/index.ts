/**
 * The three.js terrain view (implements TerrainView from ./contract). See docs/rendering.md for the pipeline:
 * the deformation is evaluated on the GPU once per edit into a displacement texture that the terrain's vertex shader
 * samples, so a frame of the deformed terrain costs what an undeformed one does. Frames are drawn on demand.
 *
 * Model space (x east, y north, z up, metres) maps to three.js as (x, z·exaggeration, −y).
 */
import * as THREE from 'three';
import type { Dem } from '../core/dem';
import { elevationRange } from '../core/dem';
import type { ControlPoint, Vec3 } from '../core/handle';
import type { DeformationParams } from '../core/deformation/params';
import { gridPointsFor } from '../core/deformation/grid';
import { gridExtent } from '../core/extent';
import type { GridPoints } from '../core/deformation/reference';
import type { CameraState, HandleGlyph, Overlays, PickResult, SecondPane, TerrainView, TerrainViewEvents, TileOptions, ViewMode, ViewportId } from './contract';
import { Evented } from './evented';
import { GpuDeformation } from './gpu-deformation';
import { TerrainMesh } from './terrain-mesh';
import { DeformedSurface } from './deformed-surface';
import { GLYPH_PIXELS, HandleGlyphs } from './glyphs';
import { VectorOverlay } from './vector-overlay';
import { type Viewport, Viewports } from './viewports';
import { NODATA_ELEVATION } from './glsl';
import { TerrainBending } from './bending';
import { renderStrip, type StripOptions } from './strip';
import { fitCameraToPicture } from './capture';
import { foldPatches } from '../core/foldover';
import type { Bending, BendingFrame } from '../core/bending';

/** Height of the map camera above the model origin (three.js units); far above any terrain. */
const MAP_CAMERA_ALTITUDE = 200_000;
/** Default oblique view: from the south, this many degrees above the horizon. */
const DEFAULT_ELEVATION_ANGLE = 32;

export function createTerrainView(container: HTMLElement): TerrainView {
  return new ThreeTerrainView(container);
}

/** Everything that belongs to one DEM; disposed as a whole on setTerrain and dispose. */
interface Terrain {
  dem: Dem;
  grid: GridPoints;
  range: { min: number; max: number };
  elevation: THREE.DataTexture;
  gpu: GpuDeformation;
  mesh: TerrainMesh;
  /** The displacement read back from the GPU (RGBA per vertex) and the picking surface, both made on first need. */
  readback: Float32Array | null;
  surface: DeformedSurface | null;
  folds: { area: number; fraction: number } | null;
  /** Cells with four valid corners. */
  validCells: number;
}

function countValidCells(g: GridPoints): number {
  const { width: w, height: h, elevations: z } = g;
  let n = 0;
  for (let r = 0; r + 1 < h; r++) {
    for (let c = 0; c + 1 < w; c++) {
      const i = r * w + c;
      if (z[i] + z[i + 1] + z[i + w] + z[i + w + 1] === z[i] + z[i + 1] + z[i + w] + z[i + w + 1]) n++;
    }
  }
  return n;
}

function elevationTexture(dem: Dem): THREE.DataTexture {
  const data = new Float32Array(dem.elevations.length);
  for (let i = 0; i < data.length; i++) {
    const z = dem.elevations[i];
    data[i] = z === z ? z : NODATA_ELEVATION;
  }
  const t = new THREE.DataTexture(data, dem.width, dem.height, THREE.RedFormat, THREE.FloatType);
  t.minFilter = t.magFilter = THREE.NearestFilter;
  t.needsUpdate = true;
  return t;
}

/** WebGL on the CPU (SwiftShader, Mesa's llvmpipe/softpipe, Microsoft's WARP): every vertex drawn costs CPU time. */
function isSoftwareRenderer(gl: WebGLRenderingContext | WebGL2RenderingContext): boolean {
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  const name = String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER) ?? '');
  return /swiftshader|llvmpipe|softpipe|software|warp/i.test(name);
}

export class ThreeTerrainView implements TerrainView {
  private readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly viewports: Viewports;
  private readonly glyphs = new HandleGlyphs();
  private readonly vectors = new VectorOverlay();
  /** Progressive bending (./bending.ts); the handles' glyphs as the UI gave them, in the flat frame. */
  private readonly bending = new TerrainBending();
  private flatGlyphs: readonly HandleGlyph[] = [];
  private readonly resizeObserver: ResizeObserver;
  /** The terrain of the DEM given to setTerrain. */
  private detail: Terrain | null = null;
  /** A coarser level of the same DEM shown while a handle is dragged (setDragPreview), kept for the next drag. */
  private preview: Terrain | null = null;
  private showing: Terrain | null = null;
  /** Whether the next setDeformation goes to the detail and shows it again (the drag ended). */
  private swapBack = false;
  private drape: THREE.Texture | null = null;
  private exaggeration = 1;
  private overlays: Overlays = { vectors: false, foldOver: false, originalContours: false };
  private original = false;
  private frameRequest = 0;
  private size = { width: 0, height: 0 };
  private disposed = false;
  private readonly events = new Evented<TerrainViewEvents>();
  /** > 0 while the view moves its own cameras: the controls' 'change' is then not the user's, and one camerachange
   *  (cause 'api') is emitted when the move is done. */
  private cameraQuiet = 0;

  readonly softwareRendering: boolean;

  constructor(private readonly container: HTMLElement) {
    if (getComputedStyle(container).position === 'static') container.style.position = 'relative';
    this.renderer = new THREE.WebGLRenderer({ antialias: false, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    const canvas = this.renderer.domElement;
    Object.assign(canvas.style, { position: 'absolute', top: '0', left: '0', width: '100%', height: '100%', display: 'block' });
    container.appendChild(canvas);
    this.softwareRendering = isSoftwareRenderer(this.renderer.getContext());
    this.scene.background = new THREE.Color(0xdde6ee);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 2.2));
    this.scene.add(this.glyphs.group, this.vectors.lines);
    this.viewports = new Viewports(container, () => this.invalidate());
    // Forwarded as the view's own events, so that the page never listens to the controls or polls the camera.
    for (const v of this.viewports.list()) {
      v.controls.addEventListener('change', () => { if (this.cameraQuiet === 0) this.events.emit('camerachange', { cause: 'gesture' }); });
      v.controls.addEventListener('start', () => this.events.emit('gesturestart', { viewport: v.id }));
      v.controls.addEventListener('end', () => this.events.emit('gestureend', { viewport: v.id }));
    }
    this.resizeObserver = new ResizeObserver(() => this.invalidate());
    this.resizeObserver.observe(container);
    this.invalidate();
  }

  on<K extends keyof TerrainViewEvents>(type: K, fn: (event: TerrainViewEvents[K]) => void): () => void {
    return this.events.on(type, fn);
  }

  off<K extends keyof TerrainViewEvents>(type: K, fn: (event: TerrainViewEvents[K]) => void): void {
    this.events.off(type, fn);
  }

  /** Runs a camera move of the view's own; `emit`: whether the model-space camera changes (one camerachange). */
  private moveCamera(f: () => void, emit = true): void {
    this.cameraQuiet++;
    try { f(); } finally { this.cameraQuiet--; }
    if (emit && this.cameraQuiet === 0) this.events.emit('camerachange', { cause: 'api' });
  }

  setTerrain(dem: Dem): void {
    this.disposeTerrains();
    this.detail = this.buildTerrain(dem);
    this.show(this.detail);
    this.vectors.update(this.detail.grid, null, 0);
    this.moveCamera(() => this.frameCameras());
    this.invalidate();
  }

  setDragPreview(dem: Dem | null): void {
    if (!this.detail) return;
    if (dem === null || dem === this.detail.dem) {
      // Back to the detail, once it shows the handles where the drag left them (the next setDeformation).
      if (this.showing !== this.detail) this.swapBack = true;
      return;
    }
    this.swapBack = false;
    if (this.preview?.dem !== dem) {
      if (this.preview) this.disposeTerrain(this.preview);
      this.preview = this.buildTerrain(dem);
    }
    this.show(this.preview);
  }

  prepareDrag(): void {
    this.terrain?.gpu.prepareIncrements();
  }

  /** One DEM's textures, deformation passes and mesh, added to the scene hidden. */
  private buildTerrain(dem: Dem): Terrain {
    const grid = gridPointsFor(dem);
    let range = elevationRange(dem.elevations);
    if (!(range.min <= range.max)) range = { min: 0, max: 0 };
    const elevation = elevationTexture(dem);
    const gpu = new GpuDeformation(this.renderer, elevation, grid);
    const mesh = new TerrainMesh({
      width: grid.width, height: grid.height, transform: grid.transform,
      position: gpu.position, surface: gpu.surface.texture, elevation, elevationRange: range,
    });
    mesh.setOriginal(this.original);
    mesh.shareUniforms(this.bending.uniforms);
    mesh.setMapOverlays({ contours: this.overlays.originalContours, folds: this.overlays.foldOver });
    mesh.setExaggeration(this.exaggeration);
    mesh.setShowFolds(this.overlays.foldOver);
    if (this.drape) mesh.setDrape(this.drape);
    this.scene.add(mesh.group);
    mesh.group.visible = false;
    return { dem, grid, range, elevation, gpu, mesh, readback: null, surface: null, folds: null, validCells: countValidCells(grid) };
  }

  /** Makes `t` the terrain drawn, picked and deformed. */
  private show(t: Terrain): void {
    for (const x of this.terrains()) x.mesh.group.visible = x === t;
    t.mesh.group.visible = true;
    this.showing = t;
    if (this.overlays.vectors) this.updateVectors();
    this.invalidate();
  }

  private terrains(): Terrain[] {
    return [this.detail, this.preview].filter((t): t is Terrain => t !== null);
  }

  /** The terrain on screen: the detail, or while a handle is dragged the coarser preview (setDragPreview). */
  private get terrain(): Terrain | null {
    return this.showing;
  }

  async setDeformation(cps: readonly ControlPoint[], params: DeformationParams, opts: { moving?: boolean } = {}): Promise<void> {
    const t = this.swapBack ? this.detail : this.terrain;
    if (!t) return;
    t.gpu.run(cps, params, { repair: !opts.moving });
    t.mesh.setPosition(t.gpu.position);
    t.readback = null;
    t.surface = null;
    t.folds = null;
    if (this.swapBack) { this.swapBack = false; this.show(t); return; }
    if (this.overlays.vectors) this.updateVectors();
    this.invalidate();
  }

  setHandles(glyphs: readonly HandleGlyph[]): void {
    this.flatGlyphs = glyphs;
    this.glyphs.set(this.bending.active ? glyphs.map((g) => ({ ...g, at: this.bending.bend(g.at), p: this.bending.bend(g.p) })) : glyphs, this.exaggeration);
    this.invalidate();
  }

  setShowOriginal(on: boolean): void {
    this.original = on;
    for (const t of this.terrains()) t.mesh.setOriginal(on);
    this.glyphs.setOriginal(on);
    this.invalidate();
  }

  setSecondPane(pane: SecondPane): void {
    this.viewports.setSecondPane(pane);
    this.size = { width: 0, height: 0 }; // re-layout on the next frame
    this.layout();
    this.invalidate();
  }

  setViewMode(mode: ViewMode): void {
    this.viewports.setMode(mode);
    this.size = { width: 0, height: 0 }; // re-layout on the next frame
    this.layout();
    this.invalidate();
  }

  setFov(degrees: number): void {
    const c = this.viewports.perspective.camera as THREE.PerspectiveCamera;
    this.moveCamera(() => {
      c.fov = degrees;
      c.updateProjectionMatrix();
    }, c.fov !== degrees);
    this.invalidate();
  }

  setExaggeration(factor: number): void {
    if (!(factor > 0)) return;
    // Keep the perspective camera's model-space view: scale its heights with the terrain.
    const s = factor / this.exaggeration;
    const v = this.viewports.perspective;
    // The three.js heights change, the model-space camera does not: no camerachange.
    this.moveCamera(() => {
      v.camera.position.y *= s;
      v.controls.target.y *= s;
      v.controls.update();
    }, false);
    this.exaggeration = factor;
    for (const t of this.terrains()) t.mesh.setExaggeration(factor);
    this.glyphs.setExaggeration(factor);
    if (this.overlays.vectors) this.updateVectors();
    this.invalidate();
  }

  setOverlays(o: Overlays): void {
    this.overlays = { ...o };
    for (const t of this.terrains()) {
      t.mesh.setShowFolds(o.foldOver);
      t.mesh.setMapOverlays({ contours: o.originalContours, folds: o.foldOver });
    }
    this.vectors.lines.visible = o.vectors;
    if (o.vectors) this.updateVectors();
    this.invalidate();
  }

  setBending(b: Bending | null, frame: BendingFrame | null): void {
    this.bending.set(b, frame);
    for (const t of this.terrains()) t.surface = null;
    this.setHandles(this.flatGlyphs);
    this.invalidate();
  }

  readBentPositions(): { width: number; height: number; data: Float32Array } | null {
    const t = this.terrain;
    if (!t) return null;
    const { width, height } = t.grid;
    return { width, height, data: this.bending.readBentPositions(this.renderer, t.gpu.position, width, height) };
  }

  renderStrip(o: StripOptions): Uint8ClampedArray {
    this.layout();
    const v = this.viewports.perspective;
    this.fitClipPlanes(v);
    const out = renderStrip(this.renderer, this.scene, v.camera as THREE.PerspectiveCamera, o, (c, h) => this.glyphs.fitToScreen(c, h));
    this.invalidate();
    return out;
  }

  async renderTile(full: { width: number; height: number }, tile: { x: number; y: number; width: number; height: number }, o: TileOptions = {}): Promise<Uint8ClampedArray> {
    this.layout();
    const { width: W, height: H } = this.size;
    const tw = tile.width, th = tile.height;
    if (!(W > 0 && H > 0 && tw >= 1 && th >= 1)) throw new Error('There is no view to render.');
    const sx = full.width / W, sy = full.height / H;
    const r = this.renderer, pixelRatio = r.getPixelRatio();
    const px = new Uint8Array(tw * th * 4);
    // The canvas itself is resized to the tile (its style stays, so the page does not re-layout) and read back in
    // this same task, so the default framebuffer's colour management matches the screen's exactly.
    const shown = this.hideForPicture(o.handles ?? true, o.overlays ?? true);
    try {
      r.setPixelRatio(1);
      r.setSize(tw, th, false);
      r.setScissorTest(true);
      for (const v of this.viewports.visible()) {
        // The viewport in the full image, rounded as three.js rounds a viewport on the canvas.
        const x0 = Math.round(v.rect.x * sx), x1 = Math.round((v.rect.x + v.rect.width) * sx);
        const y0 = Math.round(v.rect.y * sy), y1 = Math.round((v.rect.y + v.rect.height) * sy);
        const ix0 = Math.max(x0, tile.x), ix1 = Math.min(x1, tile.x + tw);
        const iy0 = Math.max(y0, tile.y), iy1 = Math.min(y1, tile.y + th);
        if (ix1 <= ix0 || iy1 <= iy0) continue;
        r.setViewport(ix0 - tile.x, th - (iy1 - tile.y), ix1 - ix0, iy1 - iy0);
        r.setScissor(ix0 - tile.x, th - (iy1 - tile.y), ix1 - ix0, iy1 - iy0);
        if (v.camera instanceof THREE.PerspectiveCamera) this.fitClipPlanes(v);
        // Proportions other than the screen's widen the view rather than stretch it.
        const fit = fitCameraToPicture(v.camera, v.rect.width / v.rect.height, (x1 - x0) / (y1 - y0));
        try {
          v.camera.setViewOffset(x1 - x0, y1 - y0, ix0 - x0, iy0 - y0, ix1 - ix0, iy1 - iy0);
          v.camera.updateMatrixWorld();
          // Sized for the viewport on screen: the glyphs cover the same share of the picture at every size.
          this.glyphs.fitToScreen(v.camera, v.rect.height * fit.taller);
          this.renderViewport(v);
          v.camera.clearViewOffset();
        } finally {
          fit.restore();
        }
      }
      const gl = r.getContext();
      gl.readPixels(0, 0, tw, th, gl.RGBA, gl.UNSIGNED_BYTE, px);
    } finally {
      shown();
      r.setScissorTest(false);
      for (const v of [this.viewports.perspective, this.viewports.map]) v.camera.clearViewOffset();
      r.setPixelRatio(pixelRatio);
      r.setSize(W, H, false);
      this.draw(); // resizing cleared the canvas: draw the screen again before the page paints
    }
    // GL rows run bottom up.
    const out = new Uint8ClampedArray(tw * th * 4);
    for (let row = 0; row < th; row++) out.set(px.subarray((th - 1 - row) * tw * 4, (th - row) * tw * 4), row * tw * 4);
    return out;
  }

  /** Hides the handles' glyphs and the overlays that a clean picture leaves out; returns what shows them again. */
  private hideForPicture(handles: boolean, overlays: boolean): () => void {
    const again: Array<() => void> = [];
    if (!handles && this.glyphs.group.visible) {
      this.glyphs.group.visible = false;
      again.push(() => { this.glyphs.group.visible = true; });
    }
    const o = this.overlays;
    if (!overlays && this.vectors.lines.visible) {
      this.vectors.lines.visible = false;
      again.push(() => { this.vectors.lines.visible = true; });
    }
    if (!overlays && (o.foldOver || o.originalContours)) {
      for (const t of this.terrains()) {
        t.mesh.setShowFolds(false);
        t.mesh.setMapOverlays({ contours: false, folds: false });
      }
      again.push(() => {
        for (const t of this.terrains()) {
          t.mesh.setShowFolds(o.foldOver);
          t.mesh.setMapOverlays({ contours: o.originalContours, folds: o.foldOver });
        }
      });
    }
    return () => { for (const f of again) f(); };
  }

  setTexture(image: ImageBitmap | HTMLImageElement | HTMLCanvasElement | null): void {
    this.drape?.dispose();
    this.drape = null;
    if (image) {
      const t = new THREE.Texture(image);
      t.flipY = false; // image row 0 is the DEM's row 0 (north)
      t.colorSpace = THREE.NoColorSpace; // the terrain shader writes sRGB values as they are
      t.anisotropy = 4;
      t.needsUpdate = true;
      this.drape = t;
    }
    for (const t of this.terrains()) t.mesh.setDrape(this.drape);
    this.invalidate();
  }

  getCamera(): CameraState {
    const p = this.viewports.perspective, m = this.viewports.map;
    return {
      position: this.toModel(p.camera.position),
      target: this.toModel(p.controls.target),
      fov: (p.camera as THREE.PerspectiveCamera).fov,
      mapCentre: [m.controls.target.x, -m.controls.target.z],
      mapHeight: this.viewports.mapHeight(),
    };
  }

  setCamera(c: Partial<CameraState>): void {
    const p = this.viewports.perspective;
    this.moveCamera(() => {
      if (c.position) p.camera.position.copy(this.toThree(c.position));
      if (c.target) p.controls.target.copy(this.toThree(c.target));
      if (c.fov !== undefined) this.setFov(c.fov);
      p.controls.update();
      if (c.mapCentre) this.viewports.setMapCentre(c.mapCentre[0], -c.mapCentre[1], MAP_CAMERA_ALTITUDE);
      if (c.mapHeight !== undefined && c.mapHeight > 0) this.viewports.setMapHeight(c.mapHeight);
    });
    this.invalidate();
  }

  setNavigationEnabled(enabled: boolean): void {
    this.viewports.setNavigationEnabled(enabled);
  }

  pick(clientX: number, clientY: number): PickResult | null {
    const t = this.terrain;
    const at = this.viewports.at(this.container, clientX, clientY);
    // The original pane is for looking: its terrain is not the one the handles move.
    if (!t || !at || at.viewport.id === 'original') return null;
    const ray = this.rayFor(at.viewport, at.ndc);
    const e = this.exaggeration;
    // The ray in model space: undo the exaggeration on the height axis (an affine map keeps t).
    const o: Vec3 = [ray.origin.x, -ray.origin.z, ray.origin.y / e];
    const d: Vec3 = [ray.direction.x, -ray.direction.z, ray.direction.y / e];
    const hit = this.surface(t).raycast(o, d);
    if (!hit) return null;
    // The surface is the bent one; the contract's points are flat (the pre-image comes from grid coordinates).
    return { viewport: at.viewport.id, point: this.bending.unbend(hit.point), preimage: hit.preimage, grid: hit.grid };
  }

  pickHandle(clientX: number, clientY: number): string | null {
    const at = this.viewports.at(this.container, clientX, clientY);
    if (!at || at.viewport.id === 'original') return null;
    let best: string | null = null, bestD = GLYPH_PIXELS * 1.6 + 3;
    for (const g of this.flatGlyphs) {
      const s = this.project(g.at, at.viewport.id);
      if (!s) continue;
      const dist = Math.hypot(s[0] - clientX, s[1] - clientY);
      if (dist <= bestD) { bestD = dist; best = g.id; }
    }
    return best;
  }

  rayToHorizontalPlane(clientX: number, clientY: number, height: number): Vec3 | null {
    const at = this.viewports.at(this.container, clientX, clientY);
    if (!at) return null;
    const ray = this.rayFor(at.viewport, at.ndc);
    if (this.bending.active && this.terrain) {
      const e = this.exaggeration;
      const o: Vec3 = [ray.origin.x, -ray.origin.z, ray.origin.y / e], d: Vec3 = [ray.direction.x, -ray.direction.z, ray.direction.y / e];
      return this.bending.rayToFlatHeight(o, d, height, this.extent(this.terrain));
    }
    const y = height * this.exaggeration;
    if (Math.abs(ray.direction.y) < 1e-12) return null;
    const s = (y - ray.origin.y) / ray.direction.y;
    if (s <= 0) return null;
    const p = ray.at(s, new THREE.Vector3());
    return [p.x, -p.z, height];
  }

  project(point: Vec3, viewport?: ViewportId): [number, number] | null {
    this.layout();
    const v = viewport ? this.viewports[viewport] : this.viewports.visible()[0];
    if (!v) return null;
    v.camera.updateMatrixWorld();
    const ndc = this.toThree(this.bending.bend(point)).project(v.camera);
    if (!(ndc.z >= -1 && ndc.z <= 1)) return null;
    const box = this.container.getBoundingClientRect();
    const r = v.rect;
    return [box.left + r.x + ((ndc.x + 1) / 2) * r.width, box.top + r.y + ((1 - ndc.y) / 2) * r.height];
  }

  readDisplacement(): { width: number; height: number; data: Float32Array } | null {
    const t = this.terrain;
    if (!t) return null;
    const rgba = this.readback(t);
    const n = t.grid.width * t.grid.height;
    const data = new Float32Array(n * 3);
    for (let i = 0; i < n; i++) {
      const valid = rgba[i * 4 + 3] > 0 || !t.gpu.deformed && t.grid.elevations[i] === t.grid.elevations[i];
      data[i * 3] = valid ? rgba[i * 4] : NaN;
      data[i * 3 + 1] = valid ? rgba[i * 4 + 1] : NaN;
      data[i * 3 + 2] = valid ? rgba[i * 4 + 2] : NaN;
    }
    return { width: t.grid.width, height: t.grid.height, data };
  }

  foldOver(): { area: number; fraction: number; steps: number | null; repaired?: boolean } {
    const t = this.terrain;
    if (!t) return { area: 0, fraction: 0, steps: null };
    if (!t.folds) {
      const n = t.gpu.countFolds();
      const a = t.grid.transform;
      // As src/core/foldover.ts: the fraction of the cells with four valid corners.
      t.folds = { area: n * Math.abs(a[1] * a[5] - a[2] * a[4]), fraction: t.validCells > 0 ? n / t.validCells : 0 };
    }
    return { ...t.folds, steps: t.gpu.steps, repaired: t.gpu.steps !== null && t.gpu.repaired };
  }

  lookAt(point: Vec3, size: number): void {
    const at = this.toThree(this.bending.bend(point));
    const p = this.viewports.perspective;
    // Same direction of view, from a distance at which the patch fills about a third of the view.
    const offset = p.camera.position.clone().sub(p.controls.target);
    const fov = ((p.camera as THREE.PerspectiveCamera).fov * Math.PI) / 180;
    const dist = Math.min(offset.length(), Math.max(3 * size / (2 * Math.tan(fov / 2)), 50));
    this.moveCamera(() => {
      p.controls.target.copy(at);
      p.camera.position.copy(at).add(offset.setLength(dist));
      p.controls.update();
      this.viewports.setMapCentre(at.x, at.z, MAP_CAMERA_ALTITUDE);
      this.viewports.setMapHeight(Math.max(3 * size, 100));
    });
    this.invalidate();
  }

  foldPatches(): Array<{ at: Vec3; size: number; cells: number }> {
    const t = this.terrain;
    if (!t) return [];
    if (!t.folds) this.foldOver();
    const b = t.gpu.foldBlocks;
    if (!b) return [];
    const rgba = this.readback(t), g = t.grid, a = g.transform;
    return foldPatches(b.counts, b.width, b.height, b.block).map((p) => {
      // The deformed position of the grid vertex nearest the patch's centre: where the fold is seen.
      const col = Math.min(g.width - 1, Math.round(p.centre[0])), row = Math.min(g.height - 1, Math.round(p.centre[1]));
      const i = row * g.width + col;
      const x = a[0] + col * a[1] + row * a[2] + rgba[i * 4], y = a[3] + col * a[4] + row * a[5] + rgba[i * 4 + 1];
      const z = g.elevations[i] + rgba[i * 4 + 2];
      const [c0, r0, c1, r1] = p.bounds;
      const size = gridExtent(a, c1 - c0, r1 - r0).longer;
      return { at: [x, y, z === z ? z : 0] as Vec3, size, cells: p.cells };
    });
  }

  async renderNow(): Promise<void> {
    this.draw();
    const gl = this.renderer.getContext();
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
  }

  dispose(): void {
    if (this.disposed) return;
    this.disposed = true;
    cancelAnimationFrame(this.frameRequest);
    this.resizeObserver.disconnect();
    this.disposeTerrains();
    this.glyphs.dispose();
    this.vectors.dispose();
    this.bending.dispose();
    this.drape?.dispose();
    this.viewports.dispose();
    this.events.clear();
    this.renderer.dispose();
    this.renderer.domElement.remove();
  }

  // --- internals ---

  private invalidate(): void {
    if (this.frameRequest || this.disposed) return;
    this.frameRequest = requestAnimationFrame(() => {
      this.frameRequest = 0;
      this.draw();
    });
  }

  private layout(): void {
    const width = this.container.clientWidth, height = this.container.clientHeight;
    if (width === this.size.width && height === this.size.height) return;
    this.size = { width, height };
    this.renderer.setSize(width, height, false);
    this.viewports.layout(width, height);
  }

  private draw(): void {
    if (this.disposed) return;
    this.layout();
    const r = this.renderer;
    const H = this.size.height;
    r.setScissorTest(true);
    for (const v of this.viewports.visible()) {
      const { x, y, width, height } = v.rect;
      r.setViewport(x, H - y - height, width, height);
      r.setScissor(x, H - y - height, width, height);
      if (v.camera instanceof THREE.PerspectiveCamera) this.fitClipPlanes(v);
      v.camera.updateMatrixWorld();
      this.glyphs.fitToScreen(v.camera, height);
      this.renderViewport(v);
    }
    r.setScissorTest(false);
  }

  /** One viewport's scene; the original pane shows the terrain as it was, without glyphs or overlays. */
  private renderViewport(v: Viewport): void {
    if (v.id !== 'original') { this.renderer.render(this.scene, v.camera); return; }
    const terrains = this.terrains(), glyphs = this.glyphs.group.visible;
    for (const t of terrains) t.mesh.setOriginal(true);
    this.glyphs.group.visible = false;
    try {
      this.renderer.render(this.scene, v.camera);
    } finally {
      for (const t of terrains) t.mesh.setOriginal(this.original);
      this.glyphs.group.visible = glyphs;
    }
  }

  /** Near and far planes that follow the orbit distance, so zooming in close does not clip the terrain. */
  private fitClipPlanes(v: Viewport): void {
    const c = v.camera as THREE.PerspectiveCamera;
    const dist = c.position.distanceTo(v.controls.target);
    const extent = this.terrain ? this.extent(this.terrain) : 1e4;
    c.near = Math.max(0.5, dist / 500);
    c.far = dist * 4 + extent * 4;
    c.updateProjectionMatrix();
  }

  private extent(t: Terrain): number {
    return gridExtent(t.grid.transform, t.grid.width, t.grid.height).longer;
  }

  /** The default views: an oblique panorama from the south, and a map of the whole DEM. */
  private frameCameras(): void {
    const t = this.terrain;
    if (!t) return;
    const { centre: [cx, cy], size: [sizeX, sizeY] } = gridExtent(t.grid.transform, t.grid.width, t.grid.height);
    const ground = ((t.range.min + t.range.max) / 2) * this.exaggeration * 0.6;
    const dist = 1.05 * Math.max(sizeX, sizeY);
    const ang = (DEFAULT_ELEVATION_ANGLE * Math.PI) / 180;
    const p = this.viewports.perspective;
    p.controls.target.set(cx, ground, -cy);
    p.camera.position.set(cx, ground + dist * Math.sin(ang), -cy + dist * Math.cos(ang));
    p.controls.maxDistance = dist * 6;
    p.controls.update();
    this.layout();
    const m = this.viewports.map;
    const aspect = Math.max(1, m.rect.width) / Math.max(1, m.rect.height);
    this.viewports.setMapCentre(cx, -cy, MAP_CAMERA_ALTITUDE);
    this.viewports.setMapHeight(1.05 * Math.max(sizeY, sizeX / aspect));
  }

  private rayFor(v: Viewport, ndc: THREE.Vector2): THREE.Ray {
    v.camera.updateMatrixWorld();
    const rc = new THREE.Raycaster();
    rc.setFromCamera(ndc, v.camera);
    return rc.ray;
  }

  private readback(t: Terrain): Float32Array {
    if (!t.readback) t.readback = t.gpu.readDisplacement();
    return t.readback;
  }

  private surface(t: Terrain): DeformedSurface {
    if (!t.surface) t.surface = new DeformedSurface(t.grid, this.bending.surfaceDisplacement(t.grid, t.gpu.deformed ? this.readback(t) : null));
    return t.surface;
  }

  private updateVectors(): void {
    const t = this.terrain;
    if (!t) return;
    this.vectors.update(t.grid, t.gpu.deformed ? this.readback(t) : null, (t.range.max + 100) * this.exaggeration);
  }

  private toThree(p: Vec3): THREE.Vector3 {
    return new THREE.Vector3(p[0], p[2] * this.exaggeration, -p[1]);
  }

  private toModel(v: THREE.Vector3): Vec3 {
    return [v.x, -v.z, v.y / this.exaggeration];
  }

  private disposeTerrain(t: Terrain): void {
    this.scene.remove(t.mesh.group);
    t.mesh.dispose();
    t.gpu.dispose();
    t.elevation.dispose();
  }

  private disposeTerrains(): void {
    for (const t of this.terrains()) this.disposeTerrain(t);
    this.detail = this.preview = this.showing = null;
    this.swapBack = false;
  }
}
