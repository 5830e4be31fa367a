/**
 * The angle of an Alt-drag that turns the selection: how far the pointer's point on the ground has turned about the
 * pivot since the press, counter-clockwise seen from above (model space: x east, y north), as "Rotate selection…"
 * counts it. It is followed frame by frame, so that going round more than half a turn keeps counting (190°, not
 * −170°) instead of jumping at ±180°.
 */

/**
 * The turn in degrees from `anchor` to `hit` about `pivot`, the one of its values ±360°·k nearest `previous` (the
 * angle at the last frame). Null where either point is on the pivot: no direction to measure from.
 */
export function turnDegrees(pivot: readonly [number, number], anchor: readonly [number, number], hit: readonly [number, number], previous = 0): number | null {
  const ax = anchor[0] - pivot[0], ay = anchor[1] - pivot[1];
  const bx = hit[0] - pivot[0], by = hit[1] - pivot[1];
  if (Math.hypot(ax, ay) < 1e-9 || Math.hypot(bx, by) < 1e-9) return null;
  const raw = (Math.atan2(ax * by - ay * bx, ax * bx + ay * by) * 180) / Math.PI;
  return raw + 360 * Math.round((previous - raw) / 360);
}
