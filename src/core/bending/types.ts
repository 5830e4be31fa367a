/**
 * Progressive bending, fg/bg vertical exaggeration and horizon curvature (Jenny, Jenny & Hurni 2010). The types of
 * the project's `bending` section and of the frame it is evaluated in. docs/bending.md states every formula.
 */

/** One control point of the bending curve. */
export interface BendingCurvePoint {
  /** Metres along the axis from the foreground edge of the DEM extent. */
  distance: number;
  /** Angle of the base against the horizontal, degrees; negative bends the base down (convex, a horizon). */
  angle: number;
}

export interface Bending {
  axis: {
    /** Azimuth of the foreground→background direction, degrees clockwise from north (model +y). */
    direction: number;
  };
  /** Control points with strictly increasing distance; empty = no bending. */
  curve: BendingCurvePoint[];
  /** Vertical exaggeration at the foreground and background edges, linear in between. */
  exaggeration: { foreground: number; background: number };
  /** Horizon curvature across the axis; radius in metres, null = none. */
  horizon: { radius: number | null };
}

/**
 * Where the bending acts, computed once per DEM (from its finest level, so that every pyramid level and tile bends
 * alike). Along coordinate s = v·axis − sMin, across coordinate t = v·across − (tMin + tMax)/2, height h = z − base.
 */
export interface BendingFrame {
  /** The axis azimuth in degrees, as in Bending.axis.direction. */
  direction: number;
  /** Unit fg→bg vector in model (x, y): (sin α, cos α). */
  axis: [number, number];
  /** Unit across vector, the axis turned 90° clockwise (to the right looking toward the background): (cos α, −sin α). */
  across: [number, number];
  /** Extremes of v·axis over the grid's corner vertices: the foreground and background edges. */
  sMin: number;
  sMax: number;
  /** Extremes of v·across over the grid's corner vertices. */
  tMin: number;
  tMax: number;
  /** sMax − sMin, at least MIN_LENGTH. */
  length: number;
  /** Elevation of the unbent base sheet: the lowest valid elevation of the grid (0 when it has none). */
  base: number;
}

/** What a preset needs to know about the DEM. A BendingFrame is one. */
export interface BendingExtent {
  direction: number;
  /** Extent length along the axis in metres. */
  length: number;
}
