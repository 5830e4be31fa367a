/**
 * The zod schema of a Berann project file, format version 1. It is the single source of truth: the TypeScript type,
 * the validation and schema/project.schema.json (via z.toJSONSchema) all come from it. docs/project-format.md
 * describes every field.
 */
import { z } from 'zod';
import { MAX_HANDLES, RADIAL_STRENGTH_LIMIT } from '../deformation/constants';
import { bendingSchema } from '../bending/schema';

export const PROJECT_FORMAT = 'berann-project';
export const PROJECT_VERSION = 1;

/** Length caps keep a hostile or corrupt file from making us hold or print megabytes of one string. */
export const MAX_NAME_LENGTH = 200;
export const MAX_DEM_NAME_LENGTH = 255;
export const MAX_ID_LENGTH = 64;
export const MAX_SOURCE_LENGTH = 2048;

/** Optional top-level sections later format revisions fill in; v1 accepts them as opaque objects and keeps them.
 *  `bending` was one of them and is now a real section (docs/bending.md). `exaggeration` stays reserved: the
 *  exported model's vertical exaggeration is `bending.exaggeration`, so this section changes no export. */
export const RESERVED_SECTIONS = ['view', 'exaggeration', 'texture', 'history'] as const;

const SAMPLE_SOURCE = /^sample:[a-z0-9-]{1,64}$/;
// A URL without whitespace or control characters; the refinement below also requires it to parse.
const HTTPS_SOURCE = /^https:\/\/[^\s\u0000-\u001f]+$/;

function isHttpsUrl(s: string): boolean {
  try {
    const u = new URL(s);
    return u.protocol === 'https:' && u.hostname.length > 0;
  } catch {
    return false;
  }
}

const finite = z.number();
const vec3 = z
  .tuple([finite, finite, finite])
  .describe('CRS X, CRS Y (degrees for a geographic CRS), elevation in metres');

const demRef = z.strictObject({
  name: z.string().min(1).max(MAX_DEM_NAME_LENGTH).describe('File name or sample id of the DEM, for messages'),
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
});

const deformation = z.strictObject({
  method: z.enum(['idw', 'mls']),
  exponent: finite.min(1),
  alpha: finite.positive(),
  influenceRadius: finite.positive().nullable(),
  preventFolds: z
    .boolean()
    .optional()
    .describe('Compose the deformation from small steps so the terrain folds far less: no fold in the continuous map, a few cells of the mesh can remain, and a handle whose path meets another\'s can miss its target (docs/deformation.md §7); absent = false'),
});

const handleId = z.string().min(1).max(MAX_ID_LENGTH);

const pointLike = (kind: 'point' | 'vertical') =>
  z.strictObject({ id: handleId, kind: z.literal(kind), from: vec3, to: vec3 });

const radial = z.strictObject({
  id: handleId,
  kind: z.literal('radial'),
  from: vec3,
  to: vec3,
  radius: finite.positive().describe('Radius of influence in metres'),
  strength: finite.min(-RADIAL_STRENGTH_LIMIT).max(RADIAL_STRENGTH_LIMIT),
});

export const handleSchema = z.discriminatedUnion('kind', [pointLike('point'), pointLike('vertical'), radial]);

const opaqueSection = z.record(z.string(), z.unknown());

export const projectSchema = z
  .strictObject({
    format: z.literal(PROJECT_FORMAT),
    version: z.literal(PROJECT_VERSION),
    name: z.string().max(MAX_NAME_LENGTH).optional(),
    dem: demRef,
    deformation,
    handles: z.array(handleSchema).max(MAX_HANDLES),
    bending: bendingSchema.optional().describe('Progressive bending, fg/bg exaggeration and horizon curvature (docs/bending.md); absent = unbent'),
    view: opaqueSection.optional(),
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
