/**
 * The zod schema of the project's optional `bending` section (format v1). The project-format owner plugs it in; a
 * project without the section is unbent (DEFAULT_BENDING).
 */
import { z } from 'zod';
import type { Bending } from './types';
import { MAX_LENGTH, MIN_LENGTH } from '../project/bounds';
import { formatNumber } from '../format-number';

export const MAX_CURVE_POINTS = 32;
/** cos θ > 0 keeps the base's along-axis coordinate increasing, so the base never turns back over itself. */
export const MAX_BENDING_ANGLE = 89;
export const MIN_EXAGGERATION = 0.1;
export const MAX_EXAGGERATION = 20;

const curvePoint = z.strictObject({
  distance: z.number({ error: 'must be a number of metres' }).min(0, { error: 'must be 0 or more metres from the foreground edge' })
    .lt(MAX_LENGTH, { error: `must be less than ${formatNumber(MAX_LENGTH)} metres from the foreground edge` }).describe('Metres along the axis from the foreground edge of the DEM extent'),
  angle: z.number({ error: 'must be a number of degrees' })
    .min(-MAX_BENDING_ANGLE, { error: `must be an angle from −${MAX_BENDING_ANGLE}° to ${MAX_BENDING_ANGLE}°` })
    .max(MAX_BENDING_ANGLE, { error: `must be an angle from −${MAX_BENDING_ANGLE}° to ${MAX_BENDING_ANGLE}°` })
    .describe('Angle of the base in degrees; negative bends it down (convex, a horizon)'),
});

const horizonRange = `must be more than ${MIN_LENGTH} and less than ${formatNumber(MAX_LENGTH)} metres, or null for none`;

const factorRange = { error: `must be a factor from ${MIN_EXAGGERATION} to ${MAX_EXAGGERATION}` };
const factor = z.number(factorRange).min(MIN_EXAGGERATION, factorRange).max(MAX_EXAGGERATION, factorRange);

export const bendingSchema = z.strictObject({
  axis: z.strictObject({
    direction: z.number({ error: 'must be a number of degrees' }).min(0, { error: 'must be an azimuth from 0° up to (not including) 360°' })
      .lt(360, { error: 'must be an azimuth from 0° up to (not including) 360°' }).describe('Azimuth of the foreground→background direction, degrees clockwise from north'),
  }),
  curve: z.array(curvePoint).max(MAX_CURVE_POINTS, { error: `may have at most ${MAX_CURVE_POINTS} points` }).superRefine((pts, ctx) => {
    for (let i = 1; i < pts.length; i++) {
      if (!(pts[i].distance > pts[i - 1].distance)) {
        ctx.addIssue({ code: 'custom', path: [i, 'distance'], input: pts[i].distance,
          message: `must be greater than the distance of the point before it (${pts[i - 1].distance})` });
      }
    }
  }).describe('Bending curve control points, distances strictly increasing'),
  exaggeration: z.strictObject({
    foreground: factor.describe('Vertical exaggeration at the foreground edge'),
    background: factor.describe('Vertical exaggeration at the background edge'),
  }),
  horizon: z.strictObject({
    radius: z.number({ error: 'must be a number of metres, or null for none' })
      .gt(MIN_LENGTH, { error: horizonRange }).lt(MAX_LENGTH, { error: horizonRange }).nullable().describe('Radius in metres of the horizon curvature across the axis; null = none'),
  }),
}) satisfies z.ZodType<Bending>;

export const DEFAULT_BENDING: Bending = Object.freeze({
  axis: Object.freeze({ direction: 0 }),
  curve: Object.freeze([]) as unknown as Bending['curve'],
  exaggeration: Object.freeze({ foreground: 1, background: 1 }),
  horizon: Object.freeze({ radius: null }),
}) as Bending;

/** Problems with a candidate bending section, each as "bending.field: problem"; empty when it is valid. */
export function bendingProblems(value: unknown): string[] {
  const r = bendingSchema.safeParse(value);
  if (r.success) return [];
  return r.error.issues.map((i) => `${['bending', ...i.path].map((k, j) => (typeof k === 'number' ? `[${k}]` : j === 0 ? String(k) : `.${String(k)}`)).join('')}: ${i.message}`);
}
