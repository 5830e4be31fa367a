import { describe, it, expect } from 'vitest';
import { DRAG_STEP_BUDGET_MS, DragDetail, MIN_DRAG_VERTICES, SOFTWARE_DRAG_VERTICES, levelVertices } from '../../src/ui/drag-detail';

// The built-in sample: 1712 × 1425 cells, shown at level 2 (428 × 356).
const W = 1712, H = 1425, COUNT = 9;

describe('the level of detail while dragging', () => {
  it('counts the vertices of each pyramid level as the pyramid halves the sides', () => {
    expect(levelVertices(W, H, 0)).toBe(W * H);
    expect(levelVertices(W, H, 2)).toBe(428 * 356);
    expect(levelVertices(1025, 1025, 1)).toBe(512 * 512);
  });

  it('without a GPU starts from the vertex budget; with one it drags the level shown', () => {
    const sw = new DragDetail(true);
    const l = sw.level(W, H, 2, COUNT);
    expect(l).toBeGreaterThan(2);
    expect(levelVertices(W, H, l)).toBeLessThanOrEqual(SOFTWARE_DRAG_VERTICES);
    expect(levelVertices(W, H, l - 1)).toBeGreaterThan(SOFTWARE_DRAG_VERTICES);
    expect(new DragDetail(false).level(W, H, 2, COUNT)).toBe(2);
    // A level shown that is already within budget stays.
    expect(sw.level(W, H, 5, COUNT)).toBe(5);
  });

  it('goes coarser when the steps are slow, never below the smallest mesh, and finer again after fast drags', () => {
    const d = new DragDetail(false);
    const v2 = levelVertices(W, H, 2);
    // Two slow steps are not yet a decision; the third is.
    expect(d.record(3 * DRAG_STEP_BUDGET_MS, v2)).toBe(false);
    expect(d.record(3 * DRAG_STEP_BUDGET_MS, v2)).toBe(false);
    expect(d.record(3 * DRAG_STEP_BUDGET_MS, v2)).toBe(true);
    expect(d.level(W, H, 2, COUNT)).toBe(3);
    // Fast steps change nothing during the drag.
    for (let i = 0; i < 6; i++) expect(d.record(DRAG_STEP_BUDGET_MS / 10, levelVertices(W, H, 3))).toBe(false);
    d.end(levelVertices(W, H, 3));
    expect(d.level(W, H, 2, COUNT)).toBe(2);
    // However slow, not below MIN_DRAG_VERTICES.
    const s = new DragDetail(true);
    for (let l = s.level(W, H, 2, COUNT), i = 0; i < 40; i++) {
      if (s.record(10 * DRAG_STEP_BUDGET_MS, levelVertices(W, H, l))) l = s.level(W, H, 2, COUNT);
    }
    expect(levelVertices(W, H, s.level(W, H, 2, COUNT))).toBeGreaterThanOrEqual(MIN_DRAG_VERTICES);
  });

  it('a median within budget keeps the level (one slow step is not enough)', () => {
    const d = new DragDetail(true);
    const l = d.level(W, H, 2, COUNT);
    expect(d.record(10 * DRAG_STEP_BUDGET_MS, 1e4)).toBe(false);
    expect(d.record(DRAG_STEP_BUDGET_MS / 2, 1e4)).toBe(false);
    expect(d.record(DRAG_STEP_BUDGET_MS / 2, 1e4)).toBe(false);
    expect(d.level(W, H, 2, COUNT)).toBe(l);
  });
});
