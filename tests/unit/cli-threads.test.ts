import { describe, it, expect } from 'vitest';
import { defaultDeformThreads, PARALLEL_PAIRS } from '../../src/cli/backends';
import type { ControlPoint } from '../../src/core/handle';
import type { DeformationParams } from '../../src/core/deformation/params';

const handles = (n: number): ControlPoint[] => Array.from({ length: n }, (_, i) => ({ kind: 'point', p: [i, 0, 0], q: [i, 1, 0], radius: 0, strength: 0 }));
const MLS: DeformationParams = { method: 'mls', exponent: 2, alpha: 1, influenceRadius: null };

describe('the default --threads of an in-memory export', () => {
  it('deforms on one thread below PARALLEL_PAIRS point–handle pairs, on every core from it', () => {
    // The export-phases benchmark's case: 1024² points × 64 handles, 6.7·10⁷ pairs.
    expect(defaultDeformThreads(1024 * 1024, handles(64), MLS, 2)).toBe(1);
    // The Fuji sample (1712 × 1425) × 71 handles, 1.7·10⁸ pairs.
    expect(defaultDeformThreads(1712 * 1425, handles(71), MLS, 8)).toBe(8);
    expect(defaultDeformThreads(PARALLEL_PAIRS / 10, handles(10), MLS, 4)).toBe(4);
    expect(defaultDeformThreads(PARALLEL_PAIRS / 10 - 1, handles(10), MLS, 4)).toBe(1);
  });

  it('counts Prevent folds as several passes, so a smaller grid then uses every core', () => {
    expect(defaultDeformThreads(1024 * 1024, handles(64), { ...MLS, preventFolds: true }, 2)).toBe(2);
    expect(defaultDeformThreads(1000, handles(3), { ...MLS, preventFolds: true }, 2)).toBe(1);
  });
});
