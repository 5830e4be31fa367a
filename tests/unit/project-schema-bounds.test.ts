// Issue #10, items 8 and 10: every number in a project is bounded, the `view` section has a schema, an overflowing
// literal (1e999 → Infinity) is refused anywhere, and names and ids cannot carry control characters (terminal escapes).
import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { z } from 'zod';
import { ProjectError, newProject, parseProject, serializeProject } from '../../src/core/project';

const SHA = 'a'.repeat(64);
const schemaPath = fileURLToPath(new URL('../../schema/project.schema.json', import.meta.url));
const fromJson = z.fromJSONSchema(JSON.parse(readFileSync(schemaPath, 'utf8')));

function base(): any {
  return {
    format: 'berann-project',
    version: 1,
    name: 'Fuji «south» 富士',
    dem: { name: 'fuji.tif', sha256: SHA, source: 'sample:fuji' },
    deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null },
    handles: [
      { id: 'summit', kind: 'point', from: [138.7274, 35.3606, 3700], to: [138.7274, 35.3606, 4200] },
      { id: 'valley', kind: 'radial', from: [138.55, 35.25, 600], to: [138.55, 35.25, 600], radius: 3000, strength: 0.4 },
    ],
  };
}

function mutate(f: (p: any) => void): any {
  const p = base();
  f(p);
  return p;
}

/** What the app writes into `view` (ProjectSession.buildProject). */
const APP_VIEW = {
  camera: { position: [1200.5, -8000, 9000], target: [0, 0, 1800], fov: 40, mapCentre: [-35.25, 12], mapHeight: 31000 },
  exaggeration: 1.5, fov: 40, viewMode: 'split', level: 1, demPrjSha256: 'b'.repeat(64),
};

function refusal(input: unknown): string {
  try {
    parseProject(input, 'p.json');
  } catch (e) {
    expect(e).toBeInstanceOf(ProjectError);
    return (e as Error).message;
  }
  throw new Error('expected the project to be refused');
}

describe('every number in a project is bounded', () => {
  const cases: Array<[string, (p: any) => void, string | RegExp]> = [
    ['a handle target 1e39 m high (beyond float32)', (p) => { p.handles[0].to[2] = 1e39; },
      'p.json: handles[0].to[2]: must be an elevation in metres, from -100,000 to 100,000'],
    ['an elevation 100 km and a metre below sea level', (p) => { p.handles[0].from[2] = -100001; }, /^p\.json: handles\[0\]\.from\[2\]: must be an elevation/],
    ['an easting of 1e308', (p) => { p.handles[0].from[0] = 1e308; },
      'p.json: handles[0].from[0]: must be a coordinate of the DEM\'s CRS, more than -100,000,000 and less than 100,000,000'],
    ['a northing of -1e8', (p) => { p.handles[1].to[1] = -1e8; }, /^p\.json: handles\[1\]\.to\[1\]: must be a coordinate/],
    ['a radius of 1e-300 m', (p) => { p.handles[1].radius = 1e-300; },
      'p.json: handles[1].radius: must be a number of metres more than 0.001 and less than 100,000,000'],
    ['a radius of 1e8 m', (p) => { p.handles[1].radius = 1e8; }, /^p\.json: handles\[1\]\.radius: must be a number of metres/],
    ['an influence radius of 1e-300 m', (p) => { p.deformation.influenceRadius = 1e-300; }, /^p\.json: deformation\.influenceRadius: must be a number of metres more than 0\.001/],
    ['an influence radius of 1e300 m', (p) => { p.deformation.influenceRadius = 1e300; }, /^p\.json: deformation\.influenceRadius: must be a number of metres/],
    ['an exponent above the panel\'s 10', (p) => { p.deformation.exponent = 10.5; }, 'p.json: deformation.exponent: must be an IDW exponent from 1 to 10'],
    ['an alpha below the panel\'s 0.1', (p) => { p.deformation.alpha = 0.05; }, 'p.json: deformation.alpha: must be an MLS exponent from 0.1 to 10'],
    ['an alpha of 1e300', (p) => { p.deformation.alpha = 1e300; }, 'p.json: deformation.alpha: must be an MLS exponent from 0.1 to 10'],
    ['a horizon radius of 1e-300 m', (p) => { p.bending = bending({ horizon: { radius: 1e-300 } }); },
      'p.json: bending.horizon.radius: must be more than 0.001 and less than 100,000,000 metres, or null for none'],
    ['a bending distance of 1e300 m', (p) => { p.bending = bending({ curve: [{ distance: 0, angle: 0 }, { distance: 1e300, angle: -10 }] }); },
      'p.json: bending.curve[1].distance: must be less than 100,000,000 metres from the foreground edge'],
  ];
  for (const [what, f, expected] of cases) {
    it(`refuses ${what}, naming the file and the field`, () => {
      const p = mutate(f);
      const msg = refusal(p);
      if (typeof expected === 'string') expect(msg).toBe(expected);
      else expect(msg).toMatch(expected);
      // The committed JSON Schema says the same.
      expect(fromJson.safeParse(p).success).toBe(false);
    });
  }

  it('accepts the limits themselves and the Parameters panel\'s whole range', () => {
    const p = mutate((p) => {
      p.handles[0].from = [99_999_999.9, -99_999_999.9, -100_000];
      p.handles[0].to = [-180, 90, 100_000];
      p.handles[1].radius = 0.0011;
      p.deformation = { method: 'mls', exponent: 10, alpha: 0.1, influenceRadius: 99_999_999 };
    });
    expect(() => parseProject(p)).not.toThrow();
    expect(fromJson.safeParse(p).success).toBe(true);
    for (const d of [{ exponent: 1, alpha: 10 }, { exponent: 2.5, alpha: 6 }]) {
      expect(() => parseProject(mutate((p) => { Object.assign(p.deformation, d); }))).not.toThrow();
    }
  });
});

function bending(over: Record<string, unknown>): unknown {
  return { axis: { direction: 0 }, curve: [], exaggeration: { foreground: 1, background: 1 }, horizon: { radius: null }, ...over };
}

describe('the view section', () => {
  it('accepts what the app writes and keeps it through a save', () => {
    const p = parseProject(mutate((p) => { p.view = APP_VIEW; }));
    expect(parseProject(serializeProject(p)).view).toEqual(APP_VIEW);
    expect(fromJson.safeParse(mutate((p) => { p.view = APP_VIEW; })).success).toBe(true);
  });

  it('refuses an overflowing literal (1e999 parses to Infinity) before it reaches the camera', () => {
    const text = JSON.stringify(mutate((p) => { p.view = APP_VIEW; }), null, 2);
    const at = (field: string) => text.replace(new RegExp(`("${field}": )[-0-9.]+`), '$11e999');
    expect(refusal(at('mapHeight'))).toBe('p.json: view.camera.mapHeight: expected a finite number');
    expect(refusal(at('exaggeration'))).toBe('p.json: view.exaggeration: expected a finite number');
    expect(refusal(text.replace('"position": [\n', '"position": [\n-1e999,').replace(/("position": \[\n-1e999,)\s*[-0-9.]+,/, '$1')))
      .toBe('p.json: view.camera.position[0]: expected a finite number');
  });

  const bad: Array<[string, unknown, string | RegExp]> = [
    ['a camera 1e300 m away', { camera: { ...APP_VIEW.camera, position: [0, 0, 1e300] } }, /^p\.json: view\.camera\.position\[2\]: must be a model-space coordinate/],
    ['a map view of no height', { camera: { ...APP_VIEW.camera, mapHeight: 0 } }, /^p\.json: view\.camera\.mapHeight: must be a number of metres more than 0\.001/],
    ['a camera without a target', { camera: { ...APP_VIEW.camera, target: undefined } }, 'p.json: view.camera.target: missing (expected an array)'],
    ['an exaggeration of 0', { exaggeration: 0 }, 'p.json: view.exaggeration: must be a factor from 0.1 to 20'],
    ['a field of view of 1000°', { fov: 1000 }, 'p.json: view.fov: must be an angle in degrees from 5 to 120'],
    ['an unknown view mode', { viewMode: 'upside-down' }, /^p\.json: view\.viewMode: expected "perspective" or "map" or "split"/],
    ['a fractional level', { level: 1.5 }, /^p\.json: view\.level: /],
    ['an unknown field', { azimuth: 120 }, 'p.json: view: unknown field "azimuth"'],
    ['a .prj checksum that is not one', { demPrjSha256: 'x' }, /^p\.json: view\.demPrjSha256: expected 64 lower-case hexadecimal digits/],
  ];
  for (const [what, view, expected] of bad) {
    it(`refuses ${what}`, () => {
      const p = mutate((p) => { p.view = view; });
      const msg = refusal(p);
      if (typeof expected === 'string') expect(msg).toBe(expected);
      else expect(msg).toMatch(expected);
      expect(fromJson.safeParse(p).success).toBe(false);
    });
  }

  it('refuses 1e999 in the free-form reserved sections too, naming where', () => {
    const text = JSON.stringify(mutate((p) => { p.history = { steps: [{ z: 1 }] }; }));
    expect(refusal(text.replace('"z":1', '"z":1e999'))).toBe(
      'p.json: history.steps[0].z: must be a finite number (an overflowing literal such as 1e999 is refused)');
    // A deeply nested section is walked without recursion.
    const deep = text.replace('{"steps":[{"z":1}]}', `{"a":${'['.repeat(50_000)}1e999${']'.repeat(50_000)}}`);
    const t0 = performance.now();
    expect(refusal(deep)).toBe('p.json: history.a[0][0][0][0][0][0][0][0][0][0][0]: holds, deeper inside, a number that is not finite (an overflowing literal such as 1e999 is refused)');
    expect(performance.now() - t0).toBeLessThan(1000);
  });
});

describe('names and ids cannot carry control characters', () => {
  const ESCAPES = ['\u001b]0;pwned\u0007', 'line\nberann: wrote /etc/passwd', 'tab\there', '\u009b31m', 'bell\u0007', 'del\u007f'];
  for (const s of ESCAPES) {
    const shown = JSON.stringify(s);
    it(`refuses ${shown} as the project's name, the DEM's name and a handle id`, () => {
      const message = 'must not contain control characters (tabs, line breaks, escape codes)';
      expect(refusal(mutate((p) => { p.name = s; }))).toBe(`p.json: name: ${message}`);
      expect(refusal(mutate((p) => { p.dem.name = s; }))).toBe(`p.json: dem.name: ${message}`);
      expect(refusal(mutate((p) => { p.handles[1].id = s; }))).toBe(`p.json: handles[1].id: ${message}`);
      for (const f of [(p: any) => { p.name = s; }, (p: any) => { p.dem.name = s; }, (p: any) => { p.handles[1].id = s; }]) {
        expect(fromJson.safeParse(mutate(f)).success).toBe(false);
      }
    });
  }

  it('refuses a C1 control in an https source', () => {
    expect(refusal(mutate((p) => { p.dem.source = 'https://example.org/\u009b2J.tif'; }))).toMatch(/^p\.json: dem\.source: expected "file"/);
  });

  it('keeps other Unicode, and a new project from a file name with controls is saveable', () => {
    expect(parseProject(base()).name).toBe('Fuji «south» 富士');
    const p = newProject({ name: 'fuji\u001b[2J\n.tif', sha256: SHA, source: 'file' }, 'My\tpanorama');
    expect(p.dem.name).toBe('fuji [2J .tif');
    expect(p.name).toBe('My panorama');
    expect(() => parseProject(serializeProject(p))).not.toThrow();
  });
});
