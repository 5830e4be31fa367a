/** An independent reader: three.js's GLTFLoader (what the app and most web viewers use) loads the export. */
import { describe, it, expect } from 'vitest';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { exportGlb } from '../../../src/core/export/glb';
import { modelSpaceFor } from '../../../src/core/model-space';
import { syntheticDem, zeroDisplacement } from './helpers';

async function load(glb: Uint8Array) {
  return new GLTFLoader().parseAsync(glb.buffer.slice(glb.byteOffset, glb.byteOffset + glb.byteLength) as ArrayBuffer, '');
}

describe('GLB in three.js', () => {
  const w = 9, h = 7;
  const dem = syntheticDem(w, h, (c, r) => 200 + 5 * c + 2 * r);
  const ms = modelSpaceFor(dem);

  for (const tileVertices of [null, 16]) {
    it(`loads with the expected extent, and a ray from above hits the front faces (${tileVertices ? 'tiled' : 'one mesh'})`, async () => {
      const d = zeroDisplacement(w, h);
      d.dz[3 * w + 4] = 30; // lift the centre vertex (the model origin for this odd-sized grid)
      const gltf = await load(exportGlb({ dem, displacement: d, modelSpace: ms, tileVertices }));
      const terrain = gltf.scene.getObjectByName('terrain')!;
      expect(terrain).toBeDefined();
      const meshes: THREE.Mesh[] = [];
      gltf.scene.traverse((o) => { if ((o as THREE.Mesh).isMesh) meshes.push(o as THREE.Mesh); });
      expect(meshes.length).toBe(tileVertices ? 6 : 1);
      for (const m of meshes) expect((m.material as THREE.Material).side).toBe(THREE.FrontSide);

      const box = new THREE.Box3().setFromObject(gltf.scene);
      expect(box.min.x).toBeCloseTo(-4 * 30, 4);
      expect(box.max.x).toBeCloseTo(4 * 30, 4);
      expect(box.min.z).toBeCloseTo(-3 * 30, 4); // north edge
      expect(box.max.y).toBeCloseTo(200 + 5 * 4 + 2 * 3 + 30, 4);

      gltf.scene.updateMatrixWorld(true);
      const down = new THREE.Raycaster(new THREE.Vector3(0, 1000, 0), new THREE.Vector3(0, -1, 0));
      const hits = down.intersectObject(gltf.scene, true);
      expect(hits.length).toBeGreaterThan(0);
      expect(hits[0].point.y).toBeCloseTo(200 + 5 * 4 + 2 * 3 + 30, 3);
      // From below, single-sided front faces are invisible: nothing is hit.
      const up = new THREE.Raycaster(new THREE.Vector3(10, -1000, 10), new THREE.Vector3(0, 1, 0));
      expect(up.intersectObject(gltf.scene, true).length).toBe(0);
    });
  }
});
