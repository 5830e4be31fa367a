/**
 * The contract between the interface (src/ui) and the renderer (src/render). The UI owns the state (the DEM, the
 * handles, the parameters, the selection) and tells the view what to show; the view never changes that state itself.
 * Like MapLibre's style/state split: the view renders what it is given and answers geometric questions (picking).
 */
import type { Dem } from '../core/dem';
import type { ControlPoint, HandleKind, Vec3 } from '../core/handle';
import type { DeformationParams } from '../core/deformation/params';
import type { Bending, BendingFrame } from '../core/bending';

export type ViewMode = 'perspective' | 'map' | 'split';
export type ViewportId = 'perspective' | 'map' | 'original';
/** What the right half of Side by side shows: the map view, or the panorama as it was before the deformation. */
export type SecondPane = 'map' | 'original';

/** A handle as the view draws it: model-space positions (the UI converts from the project's CRS coordinates). */
export interface HandleGlyph {
  id: string;
  kind: HandleKind;
  /** Original (undeformed) position, model space. */
  p: Vec3;
  /** Target position, model space. */
  q: Vec3;
  /** Where the glyph is drawn, model space (flat frame): the deformed terrain at the handle, p + d(p) with the full
   *  deformation. That is q for a point handle alone, but not inside a radial disc (the radial push is added to
   *  q − p) nor for a vertical handle on terrain that other handles move sideways. */
  at: Vec3;
  radius: number;
  strength: number;
  selected: boolean;
  /** The pointer is over this handle's glyph or its row in the Handles panel. */
  hovered?: boolean;
}

export interface PickResult {
  viewport: ViewportId;
  /** The clicked point on the deformed surface, model space. */
  point: Vec3;
  /** Its pre-image: the undeformed position of the same surface point (from the hit triangle's grid coordinates). */
  preimage: Vec3;
  /** Fractional grid (col, row) of the pre-image at the current level. */
  grid: [number, number];
}

export interface CameraState {
  /** Perspective camera: position and target in model space, vertical field of view in degrees. */
  position: Vec3;
  target: Vec3;
  fov: number;
  /** Map view: centre (model x, y) and visible height in metres. */
  mapCentre: [number, number];
  mapHeight: number;
}

/** What the view draws over the terrain. */
export interface Overlays {
  /** Displacement arrows (map view). */
  vectors: boolean;
  /** Folded cells in red; in the map view also where other terrain covers them. */
  foldOver: boolean;
  /** The original terrain's contour lines (map view), to see where the landforms were. */
  originalContours: boolean;
}

/** What a picture of the view (renderTile) includes besides the terrain; both default to true, the view as on screen. */
export interface TileOptions {
  /** The handles' glyphs (markers, origins and paths, rings). */
  handles?: boolean;
  /** The overlays shown (displacement arrows, fold-over tint, original contours). */
  overlays?: boolean;
}

/** The events a TerrainView emits (on/off): what happened to the view, with its cause. */
export interface TerrainViewEvents {
  /**
   * The camera moved (perspective or map): `cause` 'gesture' while the user orbits, pans or zooms (OrbitControls'
   * 'change'), 'api' when the page set it (setCamera, lookAt: saved views, Go to fold, a project reopening) or a new
   * terrain was framed. Emitted once per change, synchronously; listeners that save debounce it themselves.
   */
  camerachange: { cause: 'gesture' | 'api' };
  /** The user began orbiting, panning or zooming in a viewport (OrbitControls' 'start'; a wheel turn is one gesture). */
  gesturestart: { viewport: ViewportId };
  /** That gesture ended (OrbitControls' 'end'): after its last camerachange. */
  gestureend: { viewport: ViewportId };
}

export interface TerrainView {
  /** Calls `fn` on each `type` event until the returned function (or off) is called. */
  on<K extends keyof TerrainViewEvents>(type: K, fn: (event: TerrainViewEvents[K]) => void): () => void;
  off<K extends keyof TerrainViewEvents>(type: K, fn: (event: TerrainViewEvents[K]) => void): void;
  /** Shows a DEM (already at the chosen pyramid level); model space is derived from its georef. */
  setTerrain(dem: Dem): void;
  /**
   * While a handle is dragged: draws, deforms and picks `dem` instead, a coarser pyramid level of the DEM shown (same
   * extent; src/ui/drag-detail.ts chooses it), so that a drag step stays interactive without a GPU. The camera stays.
   * null: back to the DEM of setTerrain, shown from the next setDeformation on, so the detail never appears with the
   * deformation from before the drag.
   */
  setDragPreview(dem: Dem | null): void;
  /**
   * A handle was pressed and may be dragged: builds now what the drag's first step would otherwise build (the MLS
   * sums that the drag's increments update), so that the first move is an increment like the rest.
   */
  prepareDrag(): void;
  /** Whether WebGL runs on the CPU (SwiftShader, llvmpipe): every vertex drawn then costs CPU time. */
  readonly softwareRendering: boolean;
  /**
   * Re-evaluates the deformation on the GPU; resolves once the displacement texture is ready. `moving`: a drag step.
   * With Prevent folds the fold repair (up to seconds where the steps leave large folds) then waits for the next
   * call without it (the release), and the steps' result is shown meanwhile.
   */
  setDeformation(cps: readonly ControlPoint[], params: DeformationParams, opts?: { moving?: boolean }): Promise<void>;
  setHandles(glyphs: readonly HandleGlyph[]): void;
  /** "Show original": draws the terrain as it was before the deformation, the glyphs at the handles' origins. */
  setShowOriginal(on: boolean): void;
  setViewMode(mode: ViewMode): void;
  /** Side by side's right half: the map view, or the original terrain from the same camera (for looking only:
   *  nothing is picked there). */
  setSecondPane(pane: SecondPane): void;
  setFov(degrees: number): void;
  setExaggeration(factor: number): void;
  setOverlays(o: Overlays): void;
  /**
   * Progressive bending after the local deformation (docs/app-bending.md); null or a flat bending: none. `frame`
   * comes from the FINEST level (bendingFrame), so every level bends alike. While bent, every model-space point the
   * view takes or returns (glyph q, pick point, project, rayToHorizontalPlane) stays in the flat deformed frame the
   * handles live in; the view bends and unbends them itself.
   */
  setBending(b: Bending | null, frame: BendingFrame | null): void;
  /** Reads back the bent positions the GPU draws, xyz per grid vertex (NaN: no data); null without terrain (tests). */
  readBentPositions(): { width: number; height: number; data: Float32Array } | null;
  /**
   * A cylindrical strip panorama of the perspective view (src/render/strip.ts): equal yaw steps per column about the
   * camera's up axis, the camera's vertical field of view; RGBA rows top first.
   */
  renderStrip(o: { width: number; height: number; horizontalFov: number }): Uint8ClampedArray;
  /**
   * One tile of the view as if the canvas were full.width × full.height device pixels (tiled PNG export): what is on
   * screen, every visible viewport (split view included), each camera narrowed with a view offset. Screen-sized
   * glyphs keep their size relative to the view, so they grow with full size / screen size; lines stay 1 px wide.
   * RGBA rows top first, tile.width × tile.height; the tile must fit the GPU in one piece. The screen is redrawn after.
   * A full size of other proportions than the screen widens the view (src/render/capture.ts), never stretches it.
   */
  renderTile(full: { width: number; height: number }, tile: { x: number; y: number; width: number; height: number }, o?: TileOptions): Promise<Uint8ClampedArray>;
  /** Drapes an image over the terrain (null: hypsometric tint + hillshade). */
  setTexture(image: ImageBitmap | HTMLImageElement | HTMLCanvasElement | null): void;
  getCamera(): CameraState;
  setCamera(c: Partial<CameraState>): void;
  /** Enables or disables the orbit/pan/zoom controls (the UI disables them while a handle is dragged). */
  setNavigationEnabled(enabled: boolean): void;
  /** Picks the deformed surface under a client-space point. */
  pick(clientX: number, clientY: number): PickResult | null;
  /** The id of the handle glyph under a client-space point, if any. */
  pickHandle(clientX: number, clientY: number): string | null;
  /** Intersects the pointer ray with the horizontal plane z = height (model space), for horizontal drags. */
  rayToHorizontalPlane(clientX: number, clientY: number, height: number): Vec3 | null;
  /** Model-space point → client-space pixel of the viewport that shows it (for box select and tests). */
  project(point: Vec3, viewport?: ViewportId): [number, number] | null;
  /** Reads the GPU displacement texture back: dx, dy, dz per grid vertex, row-major (for tests). */
  readDisplacement(): { width: number; height: number; data: Float32Array } | null;
  /** Folded area from the last deformation, m², and as a fraction of the DEM; with Prevent folds, the number of
   *  fold-free steps the GPU took (which can be more than foldFreeStepCount's estimate), else null. */
  foldOver(): { area: number; fraction: number; steps: number | null; repaired?: boolean };
  /** Frames a model-space point (flat frame) in both cameras: the perspective camera keeps its direction and comes
   *  close enough for `size` metres to fill about a third of the view; the map centres on it. */
  lookAt(point: Vec3, size: number): void;
  /** The patches of folded cells of the terrain shown, largest first: each one's deformed position (model space,
   *  flat frame), its size in metres and its folded cells (for "Go to fold"). */
  foldPatches(): Array<{ at: Vec3; size: number; cells: number }>;
  /** Renders one frame now and waits until its pixels are readable (for benchmarks and screenshots). */
  renderNow(): Promise<void>;
  dispose(): void;
}
