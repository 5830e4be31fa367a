/**
 * Reading and writing Berann project files (docs/project-format.md). Handles are stored in the DEM's own CRS so a
 * project means the same thing at every pyramid level and in every tool (app, CLI).
 */
import type { Handle } from '../handle';
import { DEFAULT_PARAMS, type DeformationParams } from '../deformation/params';
import { DEFAULT_BENDING } from '../bending/schema';
import type { Bending } from '../bending/types';
import type { VoidFill } from '../voids';
import { ProjectError, describeIssue } from './errors';
import {
  PROJECT_FORMAT, PROJECT_VERSION, RESERVED_SECTIONS, projectSchema, withoutControlCharacters,
  type DemReference, type Project, type ProjectHandle,
} from './schema';

export { ProjectError } from './errors';
export {
  PROJECT_FORMAT, PROJECT_VERSION, RESERVED_SECTIONS, projectSchema, handleSchema, viewSchema, savedViewSchema, viewsSchema,
  withoutControlCharacters, type Project, type ProjectHandle, type DemReference, type ViewSection, type SavedView,
} from './schema';

/** Largest project text we parse; far beyond any real project (1024 handles are ~200 kB). */
export const MAX_PROJECT_CHARS = 16 * 1024 * 1024;

function fail(sourceName: string | undefined, problem: string, problems: string[] = [problem]): never {
  throw new ProjectError(sourceName ? `${sourceName}: ${problem}` : problem, problems);
}

/** Parses and validates a project (its JSON text, or the already-parsed value). Throws ProjectError whose message
 *  names the file and the first bad field. */
export function parseProject(json: unknown, sourceName?: string): Project {
  let value = json;
  if (typeof json === 'string') {
    if (json.length > MAX_PROJECT_CHARS) fail(sourceName, `too large for a project file (${json.length} characters; at most ${MAX_PROJECT_CHARS})`);
    try {
      value = JSON.parse(json);
    } catch (e) {
      fail(sourceName, `not valid JSON (${e instanceof Error ? e.message : String(e)})`);
    }
  }
  if (typeof value !== 'object' || value === null || Array.isArray(value)) fail(sourceName, 'not a Berann project (expected a JSON object)');
  const v = value as Record<string, unknown>;
  if (v.format !== PROJECT_FORMAT) fail(sourceName, `not a Berann project ("format" must be "${PROJECT_FORMAT}")`);
  // The version is checked before the fields, so a newer file gets this message rather than a list of unknown fields.
  if (v.version !== PROJECT_VERSION) {
    if (typeof v.version === 'number' && Number.isInteger(v.version) && v.version > PROJECT_VERSION) {
      fail(sourceName, `This project was written by a newer Berann (format version ${v.version}); this version reads version ${PROJECT_VERSION}.`);
    }
    fail(sourceName, `version: expected ${PROJECT_VERSION}, got ${JSON.stringify(v.version)?.slice(0, 40) ?? 'nothing'}`);
  }
  const r = projectSchema.safeParse(value, { reportInput: true });
  if (r.success) return r.data;
  const problems = r.error.issues.map(describeIssue);
  const more = problems.length > 1 ? ` (and ${problems.length - 1} more problem${problems.length > 2 ? 's' : ''})` : '';
  return fail(sourceName, problems[0] + more, problems);
}

/** A copy of a bending section in the written key order, for project files and GLB extras alike. */
export function orderedBending(b: Bending): Bending {
  return {
    axis: { direction: b.axis.direction },
    curve: b.curve.map((c) => ({ distance: c.distance, angle: c.angle })),
    exaggeration: { foreground: b.exaggeration.foreground, background: b.exaggeration.background },
    horizon: { radius: b.horizon.radius },
  };
}

/** Key order of the output, so saved files diff cleanly whatever order the object was built in. */
function ordered(p: Project): Record<string, unknown> {
  const out: Record<string, unknown> = { format: PROJECT_FORMAT, version: PROJECT_VERSION };
  if (p.name !== undefined) out.name = p.name;
  const dem: Record<string, unknown> = { name: p.dem.name, sha256: p.dem.sha256, source: p.dem.source };
  // Written only when on, like deformation.preventFolds.
  if (p.dem.fillVoids === true) dem.fillVoids = true;
  out.dem = dem;
  const d = p.deformation;
  const deformation: Record<string, unknown> = { method: d.method, exponent: d.exponent, alpha: d.alpha, influenceRadius: d.influenceRadius };
  // Written only when on, so a project that never used it keeps the bytes it had before the field existed.
  if (d.preventFolds === true) deformation.preventFolds = true;
  out.deformation = deformation;
  out.handles = p.handles.map((h) => {
    const o: Record<string, unknown> = { id: h.id, kind: h.kind, from: [...h.from], to: [...h.to] };
    if (h.kind === 'radial') { o.radius = h.radius; o.strength = h.strength; }
    return o;
  });
  if (p.bending !== undefined) out.bending = orderedBending(p.bending);
  for (const k of RESERVED_SECTIONS) {
    if (p[k] !== undefined) out[k] = p[k];
    // The saved views are written beside the view they are bookmarks of.
    if (k === 'view' && p.views !== undefined) {
      out.views = p.views.map((v) => ({ name: v.name, position: [...v.position], target: [...v.target], fov: v.fov }));
    }
  }
  return out;
}

/** The project as 2-space JSON with a fixed key order; number triples stay on one line. Validates first, so what is
 *  written can always be read back. */
export function serializeProject(p: Project): string {
  const checked = parseProject(ordered(p));
  const text = JSON.stringify(ordered(checked), null, 2);
  // Structural newlines never occur inside JSON strings (they are escaped there), so this only joins real arrays.
  return text.replace(/\[\n\s*(-?[0-9][0-9.eE+-]*(?:,\n\s*-?[0-9][0-9.eE+-]*)*)\n\s*\]/g, (_m, body: string) => `[${body.split(/,\n\s*/).join(', ')}]`) + '\n';
}

/** The project's handles in the shape the deformation code uses. */
export function handlesOf(p: Project): Handle[] {
  return p.handles.map((h: ProjectHandle) => {
    const base: Handle = { id: h.id, kind: h.kind, from: [...h.from], to: [...h.to] };
    if (h.kind === 'radial') { base.radius = h.radius; base.strength = h.strength; }
    return base;
  });
}

/** The project's deformation parameters. `preventFolds` is always set (false when the project has none), so
 *  merging them into other parameters never keeps an earlier project's setting. */
export function paramsOf(p: Project): DeformationParams {
  const d = p.deformation;
  return { method: d.method, exponent: d.exponent, alpha: d.alpha, influenceRadius: d.influenceRadius, preventFolds: d.preventFolds === true };
}

/** Which voids the project fills: 'all' when `dem.fillVoids` is true, else 'interior' (those enclosed by data). */
export function fillVoidsOf(p: Project): VoidFill {
  return p.dem.fillVoids === true ? 'all' : 'interior';
}

/** The void choice back into a project; 'interior' (the default) removes the field. */
export function withFillVoids(p: Project, which: VoidFill): Project {
  const { fillVoids: _old, ...dem } = p.dem;
  return { ...p, dem: which === 'all' ? { ...dem, fillVoids: true } : dem };
}

/** The project's bending: its `bending` section, or DEFAULT_BENDING (unbent) when it has none. */
export function bendingOf(p: Project): Bending {
  return p.bending ?? DEFAULT_BENDING;
}

/** The bending back into a project; null removes the section (the project is then unbent). */
export function withBending(p: Project, b: Bending | null): Project {
  const { bending: _old, ...rest } = p;
  return b === null ? rest : { ...rest, bending: b };
}

/** Handles back into a project, as the app does after an edit. */
export function withHandles(p: Project, handles: readonly Handle[]): Project {
  const hs: ProjectHandle[] = handles.map((h) =>
    h.kind === 'radial'
      ? { id: h.id, kind: 'radial', from: [...h.from], to: [...h.to], radius: h.radius ?? NaN, strength: h.strength ?? NaN }
      : { id: h.id, kind: h.kind, from: [...h.from], to: [...h.to] },
  );
  return { ...p, handles: hs };
}

/** An empty project for a DEM, with the default deformation parameters. */
export function newProject(dem: DemReference, name?: string): Project {
  const p: Project = {
    format: PROJECT_FORMAT,
    version: PROJECT_VERSION,
    // A file name may hold control characters (Linux allows them) that the schema refuses; spaces keep it saveable.
    dem: { name: withoutControlCharacters(dem.name), sha256: dem.sha256, source: dem.source },
    // The file's shape: preventFolds is written only when on (serializeProject), so a new project has none.
    deformation: { method: DEFAULT_PARAMS.method, exponent: DEFAULT_PARAMS.exponent, alpha: DEFAULT_PARAMS.alpha, influenceRadius: DEFAULT_PARAMS.influenceRadius },
    handles: [],
  };
  if (name !== undefined) p.name = withoutControlCharacters(name);
  return p;
}
