/**
 * The zod schema of a Berann project file, format version 1. It is the single source of truth: the TypeScript type,
 * the validation and schema/project.schema.json (via z.toJSONSchema) all come from it. docs/project-format.md
 * describes every field.
 */
import { z } from 'zod';
import { MAX_HANDLES, RADIAL_STRENGTH_LIMIT } from '../deformation/constants';
import { bendingSchema } from '../bending/schema';
import { formatNumber } from '../format-number';
import {
  MAX_ALPHA, MAX_CAMERA_COORDINATE, MAX_COORDINATE, MAX_ELEVATION, MAX_EXPONENT, MAX_FOV, MAX_LENGTH, MAX_LEVEL,
  MAX_VIEW_EXAGGERATION, MAX_VIEWS, MIN_ALPHA, MIN_EXPONENT, MIN_FOV, MIN_LENGTH, MIN_VIEW_EXAGGERATION,
} from './bounds';

export * from './bounds';

export const PROJECT_FORMAT = 'berann-project';
export const PROJECT_VERSION = 1;

/** Length caps keep a hostile or corrupt file from making us hold or print megabytes of one string. */
export const MAX_NAME_LENGTH = 200;
export const MAX_DEM_NAME_LENGTH = 255;
export const MAX_ID_LENGTH = 64;
export const MAX_SOURCE_LENGTH = 2048;

/** Optional top-level sections later format revisions fill in; v1 accepts them as opaque objects (with finite
 *  numbers) and keeps them. `bending` was one of them and is now a real section (docs/bending.md); `view`, which the
 *  app writes, now has its own schema (viewSchema) but stays in this list, which fixes the order sections are
 *  written in. `exaggeration` stays reserved: the exported model's vertical exaggeration is `bending.exaggeration`,
 *  so this section changes no export. */
export const RESERVED_SECTIONS = ['view', 'exaggeration', 'texture', 'history'] as const;

const SAMPLE_SOURCE = /^sample:[a-z0-9-]{1,64}$/;
// A URL without whitespace or control characters (C0, DEL, C1); the refinement below also requires it to parse.
const HTTPS_SOURCE = /^https:\/\/[^\s\u0000-\u001f\u007f-\u009f]+$/;

function isHttpsUrl(s: string): boolean {
  try {
    const u = new URL(s);
    return u.protocol === 'https:' && u.hostname.length > 0;
  } catch {
    return false;
  }
}

// Not toLocaleString: ICU's first use would cost every CLI start ~17 ms (src/core/format-number.ts).
const fmt = (n: number) => formatNumber(n, 3);

/** A number in [lo, hi] (or (lo, hi) for the open ends), refused in the user's words: `must be <what> from lo to hi`. */
function bounded(lo: number, hi: number, what: string, open: { lo?: boolean; hi?: boolean } = {}): z.ZodNumber {
  const range = `${open.lo ? 'more than' : 'from'} ${fmt(lo)} ${open.lo && open.hi ? 'and less than' : open.hi ? 'to less than' : 'to'} ${fmt(hi)}`;
  const error = { error: `must be ${what} ${range}` };
  const n = z.number();
  const withLo = open.lo ? n.gt(lo, error) : n.min(lo, error);
  return open.hi ? withLo.lt(hi, error) : withLo.max(hi, error);
}

const coordinate = bounded(-MAX_COORDINATE, MAX_COORDINATE, 'a coordinate of the DEM\'s CRS,', { lo: true, hi: true });
const elevation = bounded(-MAX_ELEVATION, MAX_ELEVATION, 'an elevation in metres,');
const length = (what: string) => bounded(MIN_LENGTH, MAX_LENGTH, what, { lo: true, hi: true });
const vec3 = z
  .tuple([coordinate, coordinate, elevation])
  .describe(`CRS X, CRS Y (degrees for a geographic CRS), |X|, |Y| < ${MAX_COORDINATE}; elevation in metres, |z| <= ${MAX_ELEVATION}`);

/** C0 controls, DEL and C1 controls: printed raw they can retitle a terminal or fake a line of output. */
const CONTROL_CHARACTERS = /[\u0000-\u001f\u007f-\u009f]/g;
const NO_CONTROL_CHARACTERS = /^[^\u0000-\u001f\u007f-\u009f]*$/;
const plainText = (max: number, min = 0) =>
  (min > 0 ? z.string().min(min) : z.string()).max(max).regex(NO_CONTROL_CHARACTERS, { error: 'must not contain control characters (tabs, line breaks, escape codes)' });

/** A name the schema accepts: control characters become spaces. For names taken from elsewhere (a file name). */
export function withoutControlCharacters(s: string): string {
  return s.replace(CONTROL_CHARACTERS, ' ');
}

const demRef = z.strictObject({
  name: plainText(MAX_DEM_NAME_LENGTH, 1).describe('File name or sample id of the DEM, for messages'),
  sha256: z.string().regex(/^[0-9a-f]{64}$/, { error: 'expected 64 lower-case hexadecimal digits (a SHA-256)' }),
  source: z
    .string()
    .max(MAX_SOURCE_LENGTH)
    .refine((s) => s === 'file' || SAMPLE_SOURCE.test(s) || (HTTPS_SOURCE.test(s) && isHttpsUrl(s)), {
      error: 'expected "file", "sample:<id>" (id of a-z, 0-9, -) or an https:// URL',
    })
    .describe('Where the DEM came from: "file", "sample:<id>" or an https:// URL')
    .meta({ pattern: `^(file|${SAMPLE_SOURCE.source.slice(1, -1)}|${HTTPS_SOURCE.source.slice(1, -1)})$` }),
  fillVoids: z
    .boolean()
    .optional()
    .describe('Fill every void, also those that reach the DEM\'s edge (docs/formats.md, Void filling); absent = false: only the voids enclosed by data are filled'),
  remote: z
    .strictObject({
      size: z.number().int().min(0).max(Number.MAX_SAFE_INTEGER).optional().describe('Content-Length in bytes, when the server gave one'),
      version: plainText(256).optional().describe('The ETag, else Last-Modified, when the server gave one'),
    })
    .optional()
    .describe('Only for an https DEM too large to read whole (docs/links.md): sha256 is then that of "berann-remote-dem\\n<source>\\n<size>\\n<version>", not of the bytes, and the file is recognised by its size'),
});

const deformation = z.strictObject({
  method: z.enum(['idw', 'mls']),
  exponent: bounded(MIN_EXPONENT, MAX_EXPONENT, 'an IDW exponent'),
  alpha: bounded(MIN_ALPHA, MAX_ALPHA, 'an MLS exponent'),
  influenceRadius: length('a number of metres').nullable(),
  preventFolds: z
    .boolean()
    .optional()
    .describe('Compose the deformation from small steps and untangle the cells they still fold on the mesh, so the terrain does not fold; where two handles swap places some folds can remain (docs/deformation.md §7); absent = false'),
});

const handleId = plainText(MAX_ID_LENGTH, 1);

const pointLike = (kind: 'point' | 'vertical') =>
  z.strictObject({ id: handleId, kind: z.literal(kind), from: vec3, to: vec3 });

const radial = z.strictObject({
  id: handleId,
  kind: z.literal('radial'),
  from: vec3,
  to: vec3,
  radius: length('a number of metres').describe('Radius of influence in metres'),
  strength: bounded(-RADIAL_STRENGTH_LIMIT, RADIAL_STRENGTH_LIMIT, 'a strength'),
});

export const handleSchema = z.discriminatedUnion('kind', [pointLike('point'), pointLike('vertical'), radial]);

const cameraCoordinate = bounded(-MAX_CAMERA_COORDINATE, MAX_CAMERA_COORDINATE, 'a model-space coordinate in metres,', { lo: true, hi: true });
const cameraPoint = z.tuple([cameraCoordinate, cameraCoordinate, cameraCoordinate]);

/** The app's camera (CameraState in src/render/contract.ts): what `setCamera` is given on reopening. */
const camera = z.strictObject({
  position: cameraPoint.describe('Perspective camera position, model-space metres'),
  target: cameraPoint.describe('Point the perspective camera looks at, model-space metres'),
  fov: bounded(0, 180, 'an angle in degrees', { lo: true, hi: true }).describe('Vertical field of view of the perspective camera, degrees'),
  mapCentre: z.tuple([cameraCoordinate, cameraCoordinate]).describe('Centre of the map view, model-space x, y in metres'),
  mapHeight: bounded(MIN_LENGTH, MAX_CAMERA_COORDINATE, 'a number of metres', { lo: true, hi: true }).describe('Visible height of the map view, metres'),
});

/** The overlay toggles (Overlays in src/render/contract.ts); a missing one reads as off. */
const overlays = z.strictObject({
  vectors: z.boolean().optional().describe('Displacement arrows (map view)'),
  foldOver: z.boolean().optional().describe('Folded cells in red'),
  originalContours: z.boolean().optional().describe('The original terrain\'s contour lines (map view)'),
});

/** What the app saves of its view (ViewSection): restored on reopening, never part of an export. */
export const viewSchema = z.strictObject({
  camera: camera.optional(),
  exaggeration: bounded(MIN_VIEW_EXAGGERATION, MAX_VIEW_EXAGGERATION, 'a factor').optional().describe('Vertical exaggeration of the view only'),
  fov: bounded(MIN_FOV, MAX_FOV, 'an angle in degrees').optional().describe('Field of view of the Parameters panel, degrees'),
  viewMode: z.enum(['perspective', 'map', 'split']).optional(),
  level: z.int().min(0).max(MAX_LEVEL).optional().describe('Pyramid level of the preview; 0 = full resolution'),
  demPrjSha256: z.string().regex(/^[0-9a-f]{64}$/, { error: 'expected 64 lower-case hexadecimal digits (a SHA-256)' }).optional()
    .describe('SHA-256 of the .prj stored with an ESRI grid, to reopen it with its CRS'),
  overlays: overlays.optional().describe('The Overlays panel\'s toggles'),
});

export type ViewSection = z.infer<typeof viewSchema>;

/** A saved view: a named perspective camera the cartographer comes back to (the Views panel). The field of view has
 *  the Parameters panel's range, since going to a view sets that field too. */
export const savedViewSchema = z.strictObject({
  name: plainText(MAX_NAME_LENGTH, 1).describe('The name shown in the Views panel, unique within the project'),
  position: cameraPoint.describe('Camera position, model-space metres'),
  target: cameraPoint.describe('Point the camera looks at, model-space metres'),
  fov: bounded(MIN_FOV, MAX_FOV, 'an angle in degrees').describe('Vertical field of view, degrees'),
});

export type SavedView = z.infer<typeof savedViewSchema>;

/** Saved views in the order the cartographer made them; names are unique so that each can be told apart. */
export const viewsSchema = z.array(savedViewSchema).max(MAX_VIEWS).superRefine((views, ctx) => {
  const seen = new Map<string, number>();
  views.forEach((v, i) => {
    const first = seen.get(v.name);
    if (first === undefined) seen.set(v.name, i);
    else ctx.addIssue({ code: 'custom', path: [i, 'name'], message: `duplicate view name "${v.name}" (also used by views[${first}])` });
  });
});

/** Where a reserved section holds a number that is not finite (an overflowing literal such as 1e999 parses to
 *  Infinity), or null. Iterative, and each node keeps only a link to its parent, so a deeply nested section costs
 *  linear time and cannot overflow the stack. */
function nonFiniteAt(root: unknown): PropertyKey[] | null {
  const nodes: Array<{ parent: number; key: PropertyKey }> = [];
  const stack: Array<[unknown, number]> = [[root, -1]];
  while (stack.length > 0) {
    const [v, at] = stack.pop()!;
    if (typeof v === 'number') {
      if (Number.isFinite(v)) continue;
      const path: PropertyKey[] = [];
      for (let i = at; i >= 0; i = nodes[i].parent) path.push(nodes[i].key);
      return path.reverse();
    }
    if (typeof v !== 'object' || v === null) continue;
    const array = Array.isArray(v);
    for (const [k, child] of Object.entries(v)) {
      if (typeof child !== 'number' && (typeof child !== 'object' || child === null)) continue;
      nodes.push({ parent: at, key: array ? Number(k) : k });
      stack.push([child, nodes.length - 1]);
    }
  }
  return null;
}

/** Deeper than this, a message names only the start of the path: a hostile file must not get a 100 kB sentence. */
const MAX_REPORTED_DEPTH = 12;

const opaqueSection = z.record(z.string(), z.unknown()).superRefine((section, ctx) => {
  const at = nonFiniteAt(section);
  if (!at) return;
  const deep = at.length > MAX_REPORTED_DEPTH;
  ctx.addIssue({
    code: 'custom', path: at.slice(0, MAX_REPORTED_DEPTH), input: undefined,
    message: `${deep ? 'holds, deeper inside, a number that is not finite' : 'must be a finite number'} (an overflowing literal such as 1e999 is refused)`,
  });
});

export const projectSchema = z
  .strictObject({
    format: z.literal(PROJECT_FORMAT),
    version: z.literal(PROJECT_VERSION),
    name: plainText(MAX_NAME_LENGTH).optional(),
    dem: demRef,
    deformation,
    handles: z.array(handleSchema).max(MAX_HANDLES),
    bending: bendingSchema.optional().describe('Progressive bending, fg/bg exaggeration and horizon curvature (docs/bending.md); absent = unbent'),
    view: viewSchema.optional().describe('The app\'s view: camera, view settings, pyramid level (docs/project-format.md)'),
    views: viewsSchema.optional().describe('Saved views: named camera bookmarks (docs/project-format.md); absent = none'),
    exaggeration: opaqueSection.optional(),
    texture: opaqueSection.optional(),
    history: opaqueSection.optional(),
  })
  .meta({ title: 'Berann project', description: 'A Berann project file, format version 1 (docs/project-format.md)' })
  .superRefine((p, ctx) => {
    const seen = new Map<string, number>();
    p.handles.forEach((h, i) => {
      const first = seen.get(h.id);
      if (first === undefined) seen.set(h.id, i);
      else ctx.addIssue({ code: 'custom', path: ['handles', i, 'id'], message: `duplicate handle id "${h.id}" (also used by handles[${first}])` });
    });
  });

export type Project = z.infer<typeof projectSchema>;
export type ProjectHandle = z.infer<typeof handleSchema>;
export type DemReference = Project['dem'];
