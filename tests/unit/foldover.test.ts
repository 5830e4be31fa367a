import { describe, it, expect } from 'vitest';
import { detectFoldOver } from '../../src/core/foldover';
import { deformGridReference, type GridPoints } from '../../src/core/deformation/reference';
import type { ControlPoint } from '../../src/core/handle';
import { DEFAULT_PARAMS } from '../../src/core/deformation/params';

function flatGrid(w: number, h: number, cell: number, southUp = false): GridPoints {
  const el = new Float32Array(w * h).fill(1000);
  const y0 = ((h - 1) / 2) * cell;
  return { width: w, height: h, elevations: el, transform: [-((w - 1) / 2) * cell, cell, 0, southUp ? -y0 : y0, 0, southUp ? cell : -cell] };
}
const point = (p: [number, number, number], q: [number, number, number]): ControlPoint => ({ kind: 'point', p, q, radius: 0, strength: 0 });

describe('fold-over detection', () => {
  it('finds the fold of two IDW handles dragged past each other', () => {
    const g = flatGrid(81, 81, 25);
    const cps = [point([-300, 0, 1000], [400, 0, 1000]), point([300, 0, 1000], [-400, 0, 1000])];
    const f = detectFoldOver(g, deformGridReference(g, cps, DEFAULT_PARAMS));
    expect(f.flags.length).toBe(80 * 80);
    expect(f.foldedCells).toBeGreaterThan(10);
    expect(f.area).toBeCloseTo(f.foldedCells * 625, 6);
    expect(f.fraction).toBeCloseTo(f.foldedCells / 6400, 12);
    // The fold is between the handles: the cell at the centre is folded, a corner cell is not.
    expect(f.flags[40 * 80 + 39]).toBe(1);
    expect(f.flags[0]).toBe(0);
  });

  it('reports nothing for a gentle deformation, north-up and south-up', () => {
    for (const southUp of [false, true]) {
      const g = flatGrid(61, 41, 30, southUp);
      const cps = [point([0, 0, 1000], [60, 40, 1200]), point([600, 300, 1000], [600, 300, 1000]), point([-600, -300, 1000], [-600, -300, 1000])];
      const f = detectFoldOver(g, deformGridReference(g, cps, DEFAULT_PARAMS));
      expect(f.foldedCells).toBe(0);
      expect(f.area).toBe(0);
      expect(f.fraction).toBe(0);
    }
  });

  it('flags a single cell whose corner is pushed across its diagonal, and skips cells with a NaN corner', () => {
    const g = flatGrid(4, 4, 10);
    const n = 16;
    const d = { width: 4, height: 4, dx: new Float32Array(n), dy: new Float32Array(n), dz: new Float32Array(n) };
    // Vertex (1,1) moved 15 m east, past its eastern neighbour: the cell to its south-east turns over.
    d.dx[1 * 4 + 1] = 15;
    const f = detectFoldOver(g, d);
    expect(f.flags[1 * 3 + 1]).toBe(1);
    expect(f.flags[2 * 3 + 2]).toBe(0);
    g.elevations[1 * 4 + 1] = NaN;
    const f2 = detectFoldOver(g, d);
    expect(f2.foldedCells).toBe(0);
    expect(f2.fraction).toBe(0);
    expect(f2.flags[0]).toBe(0);
  });
});
