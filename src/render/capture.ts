/**
 * A picture whose proportions differ from the view on screen (an exact pixel size for print): the camera shows at
 * least what the screen shows, never stretched. A wider picture keeps the screen's height of view and shows more at
 * the sides; a taller one keeps its width and shows more above and below.
 */
import * as THREE from 'three';

/**
 * Fits `camera` to a picture of `pictureAspect` (width / height) framed from a screen of `screenAspect`. `taller`:
 * how much more height of view the picture shows than the screen (1 unless it is narrower), so that screen-sized
 * glyphs can keep their size on the terrain. `restore` puts the camera back.
 */
export function fitCameraToPicture(camera: THREE.PerspectiveCamera | THREE.OrthographicCamera, screenAspect: number, pictureAspect: number): { taller: number; restore: () => void } {
  const taller = Math.max(1, screenAspect / pictureAspect);
  if (camera instanceof THREE.PerspectiveCamera) {
    const { fov, aspect } = camera;
    camera.aspect = pictureAspect;
    camera.fov = (2 * Math.atan(Math.tan((fov * Math.PI) / 360) * taller) * 180) / Math.PI;
    camera.updateProjectionMatrix();
    return { taller, restore: () => { camera.fov = fov; camera.aspect = aspect; camera.updateProjectionMatrix(); } };
  }
  const { left, right, top, bottom } = camera;
  const cx = (left + right) / 2, cy = (top + bottom) / 2;
  const halfHeight = ((top - bottom) / 2) * taller, halfWidth = halfHeight * pictureAspect;
  camera.left = cx - halfWidth; camera.right = cx + halfWidth;
  camera.top = cy + halfHeight; camera.bottom = cy - halfHeight;
  camera.updateProjectionMatrix();
  return { taller, restore: () => { Object.assign(camera, { left, right, top, bottom }); camera.updateProjectionMatrix(); } };
}
