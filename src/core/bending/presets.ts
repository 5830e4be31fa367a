/**
 * Starting points for the curve editor. Distances are fractions of the extent's length along the axis, so a preset
 * fits any DEM; the user edits the result.
 */
import type { Bending, BendingCurvePoint, BendingExtent } from './types';

export type BendingPresetName = 'flat' | 'berann' | 'horizonless';

const curve = (L: number, pts: [number, number][]): BendingCurvePoint[] => pts.map(([u, angle]) => ({ distance: u * L, angle }));

export const BENDING_PRESETS: Record<BendingPresetName, (extent: BendingExtent) => Bending> = {
  /** No bending: the identity. */
  flat: ({ direction }) => ({ axis: { direction }, curve: [], exaggeration: { foreground: 1, background: 1 }, horizon: { radius: null } }),
  /**
   * After the paper's Figure 5: a flat foreground seen steeply from above, a base that bends down ever faster
   * (convex) toward a background seen at a grazing angle, where mountains form the horizon; background heights
   * exaggerated ×1.5 and the background corners falling away across the axis.
   */
  berann: ({ direction, length }) => ({
    axis: { direction },
    curve: curve(length, [[0, 0], [0.3, -2], [0.6, -10], [1, -30]]),
    exaggeration: { foreground: 1, background: 1.5 },
    horizon: { radius: 4 * length },
  }),
  /** The base bends up toward the background (concave), so the background faces the viewer and no horizon forms. */
  horizonless: ({ direction, length }) => ({
    axis: { direction },
    curve: curve(length, [[0, 0], [0.4, 4], [1, 25]]),
    exaggeration: { foreground: 1, background: 1 },
    horizon: { radius: null },
  }),
};
