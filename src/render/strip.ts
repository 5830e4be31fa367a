/**
 * A cylindrical strip panorama of the current perspective view: columns are equal steps of yaw about the camera's
 * own up axis (a cylinder around it), rows are the perspective camera's rows. It is rendered in vertical slices,
 * each an ordinary perspective of a few columns aimed at its own yaw; within a slice of a few degrees the
 * difference between tan(α) and α is far below a pixel. The centre column is the perspective view's centre column.
 */
import * as THREE from 'three';

export interface StripOptions {
  /** Image size in pixels. */
  width: number;
  height: number;
  /** Horizontal field of view in degrees, up to 359 (the vertical one is the camera's). */
  horizontalFov: number;
}

/** Columns per slice: 32 at most, so a 120° strip 2048 px wide needs 64 renders. */
const SLICE_COLUMNS = 32;

/** Renders the strip; RGBA rows top first. `beforeSlice` lets the caller fit screen-sized markers to each camera. */
export function renderStrip(renderer: THREE.WebGLRenderer, scene: THREE.Scene, camera: THREE.PerspectiveCamera, o: StripOptions,
  beforeSlice: (c: THREE.PerspectiveCamera, height: number) => void): Uint8ClampedArray {
  const { width: W, height: H } = o;
  if (!(W >= 1 && H >= 1 && W <= 8192 && H <= 8192)) throw new Error(`A strip panorama of ${W}×${H} pixels is not possible; choose 1 to 8192 pixels per side.`);
  if (!(o.horizontalFov > 0 && o.horizontalFov < 360)) throw new Error(`A strip panorama needs a horizontal field of view between 0° and 360°, not ${o.horizontalFov}°.`);
  const target = new THREE.WebGLRenderTarget(W, H, { type: THREE.UnsignedByteType, format: THREE.RGBAFormat, depthBuffer: true });
  const hfov = THREE.MathUtils.degToRad(o.horizontalFov);
  const cam = camera.clone();
  camera.updateMatrixWorld();
  const up = new THREE.Vector3(0, 1, 0).applyQuaternion(camera.quaternion);
  const previous = renderer.getRenderTarget();
  // The target is not colour-managed: three clears it with the background's linear values, the canvas with its sRGB
  // ones. Hand the target the sRGB values, as the terrain shader writes its colours as they are.
  const background = scene.background;
  if (background instanceof THREE.Color) {
    const srgb = background.getRGB({ r: 0, g: 0, b: 0 }, THREE.SRGBColorSpace);
    scene.background = new THREE.Color().setRGB(srgb.r, srgb.g, srgb.b, THREE.LinearSRGBColorSpace);
  }
  // A render target carries its own viewport and scissor (in its own pixels, whatever the canvas's pixel ratio).
  target.scissorTest = true;
  const tanHalfV = Math.tan(THREE.MathUtils.degToRad(camera.fov) / 2);
  try {
    for (let c0 = 0; c0 < W; c0 += SLICE_COLUMNS) {
      const cols = Math.min(SLICE_COLUMNS, W - c0);
      // The slice's centre yaw; positive yaw turns right, i.e. a negative rotation about up.
      const yaw = ((c0 + cols / 2) / W - 0.5) * hfov;
      const span = (cols / W) * hfov;
      cam.quaternion.copy(camera.quaternion).premultiply(new THREE.Quaternion().setFromAxisAngle(up, -yaw));
      cam.position.copy(camera.position);
      cam.fov = camera.fov;
      cam.aspect = Math.tan(span / 2) / tanHalfV;
      cam.near = camera.near; cam.far = camera.far;
      cam.updateProjectionMatrix();
      cam.updateMatrixWorld();
      beforeSlice(cam, H);
      target.viewport.set(c0, 0, cols, H);
      target.scissor.set(c0, 0, cols, H);
      renderer.setRenderTarget(target);
      renderer.render(scene, cam);
    }
    const px = new Uint8Array(W * H * 4);
    renderer.readRenderTargetPixels(target, 0, 0, W, H, px);
    // GL rows run bottom up.
    const out = new Uint8ClampedArray(W * H * 4);
    for (let r = 0; r < H; r++) out.set(px.subarray((H - 1 - r) * W * 4, (H - r) * W * 4), r * W * 4);
    return out;
  } finally {
    renderer.setRenderTarget(previous);
    scene.background = background;
    target.dispose();
  }
}
