import { describe, expect, it } from 'vitest';
import {
  ProjectError, handlesOf, newProject, paramsOf, parseProject, serializeProject, withHandles, type Project,
} from '../../src/core/project';
import { MAX_HANDLES, RADIAL_STRENGTH_LIMIT } from '../../src/core/deformation/constants';

const SHA = 'ab'.repeat(32);

function valid(): Record<string, any> {
  return {
    format: 'berann-project',
    version: 1,
    name: 'Fuji panorama',
    dem: { name: 'fuji_srtm1_cog.tif', sha256: SHA, source: 'sample:fuji' },
    deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null },
    handles: [
      { id: 'h1', kind: 'point', from: [138.7274, 35.3606, 3700], to: [138.73, 35.35, 3900] },
      { id: 'h2', kind: 'vertical', from: [138.6, 35.2, 1200], to: [138.6, 35.2, 900] },
      { id: 'h3', kind: 'radial', from: [138.8, 35.4, 800], to: [138.8, 35.4, 800], radius: 500, strength: 0.3 },
    ],
  };
}

/** The message parseProject throws for this input. */
function problem(input: unknown, name = 'p.json'): string {
  try {
    parseProject(input, name);
  } catch (e) {
    expect(e).toBeInstanceOf(ProjectError);
    return (e as Error).message;
  }
  throw new Error('parseProject accepted the input');
}

function mutate(f: (p: Record<string, any>) => void): Record<string, any> {
  const p = valid();
  f(p);
  return p;
}

describe('parseProject: valid projects', () => {
  it('round-trips through serializeProject, from text and from an object', () => {
    const p = parseProject(JSON.stringify(valid()), 'fuji.json');
    expect(p).toEqual(valid());
    const text = serializeProject(p);
    expect(parseProject(text)).toEqual(p);
    expect(serializeProject(parseProject(text))).toBe(text);
  });

  it('accepts mls with an influence radius, https and file sources, and no name', () => {
    const p = mutate((p) => {
      delete p.name;
      p.deformation = { method: 'mls', exponent: 1, alpha: 0.5, influenceRadius: 2500 };
      p.dem.source = 'https://example.org/dems/fuji.tif?x=1';
    });
    expect(parseProject(p).deformation.influenceRadius).toBe(2500);
    expect(parseProject(mutate((p) => { p.dem.source = 'file'; })).dem.source).toBe('file');
  });

  it('accepts strength exactly at the limit and an empty handle list', () => {
    const p = mutate((p) => { p.handles = [{ ...p.handles[2], strength: -RADIAL_STRENGTH_LIMIT }]; });
    expect(parseProject(p).handles[0]).toMatchObject({ strength: -RADIAL_STRENGTH_LIMIT });
    expect(parseProject(mutate((p) => { p.handles = []; })).handles).toEqual([]);
  });

  it('accepts and preserves the reserved sections as opaque objects', () => {
    const p = mutate((p) => {
      p.exaggeration = { azimuth: 120, camera: { fov: 40 } };
      p.history = { steps: [1, 2, 3] };
    });
    const back = parseProject(serializeProject(parseProject(p)));
    expect(back.exaggeration).toEqual({ azimuth: 120, camera: { fov: 40 } });
    expect(back.history).toEqual({ steps: [1, 2, 3] });
    expect(problem(mutate((p) => { p.view = 3; }))).toBe('p.json: view: expected an object, got a number');
  });

  it('serializes with a fixed key order, 2-space indentation and one-line coordinates', () => {
    const shuffled = { handles: valid().handles.map((h: any) => ({ to: h.to, from: h.from, ...h })), deformation: valid().deformation, dem: valid().dem, version: 1, format: 'berann-project', name: 'Fuji panorama' };
    const text = serializeProject(parseProject(shuffled));
    expect(text).toBe(serializeProject(parseProject(valid())));
    expect(Object.keys(JSON.parse(text))).toEqual(['format', 'version', 'name', 'dem', 'deformation', 'handles']);
    expect(Object.keys(JSON.parse(text).handles[2])).toEqual(['id', 'kind', 'from', 'to', 'radius', 'strength']);
    expect(text).toContain('\n  "version": 1,');
    expect(text).toContain('"from": [138.7274, 35.3606, 3700]');
    expect(text.endsWith('}\n')).toBe(true);
  });

  it('does not rewrite brackets inside strings', () => {
    const p = parseProject(mutate((p) => { p.name = '[1,2] [3]'; }));
    expect(parseProject(serializeProject(p)).name).toBe('[1,2] [3]');
  });

  it('serializeProject refuses an invalid project rather than writing it', () => {
    const p = parseProject(valid());
    (p.handles[0].from as number[])[0] = NaN;
    expect(() => serializeProject(p)).toThrow(/handles\[0\]\.from\[0\]/);
  });

  it('handlesOf, paramsOf, withHandles and newProject', () => {
    const p = parseProject(valid());
    const hs = handlesOf(p);
    expect(hs.map((h) => h.kind)).toEqual(['point', 'vertical', 'radial']);
    expect(hs[0].radius).toBeUndefined();
    expect(hs[2]).toMatchObject({ radius: 500, strength: 0.3 });
    hs[0].from[0] = 0; // a copy: the project is untouched
    expect(p.handles[0].from[0]).toBe(138.7274);
    expect(paramsOf(p)).toEqual({ method: 'idw', exponent: 2, alpha: 1, influenceRadius: null, preventFolds: false });
    const np = withHandles(newProject(p.dem, 'x'), handlesOf(p));
    expect(parseProject(serializeProject(np)).handles).toEqual(p.handles);
    expect(newProject(p.dem).handles).toEqual([]);
  });
});

describe('parseProject: each bad field is named', () => {
  const cases: [string, unknown, string | RegExp][] = [
    ['a string coordinate', mutate((p) => { p.handles[2].to[1] = 'x'; }), 'p.json: handles[2].to[1]: expected a number, got a string'],
    ['a null coordinate', mutate((p) => { p.handles[0].from[2] = null; }), 'p.json: handles[0].from[2]: expected a number, got null'],
    ['a two-element coordinate', mutate((p) => { p.handles[1].from = [1, 2]; }), 'p.json: handles[1].from: too few items (expected 3)'],
    ['an overflowing number (1e999 → Infinity)', '{"format":"berann-project","version":1,"dem":{"name":"a","sha256":"' + SHA + '","source":"file"},"deformation":{"method":"idw","exponent":2,"alpha":1,"influenceRadius":null},"handles":[{"id":"a","kind":"point","from":[1e999,0,0],"to":[0,0,0]}]}', 'p.json: handles[0].from[0]: expected a finite number'],
    ['a missing dem', mutate((p) => { delete p.dem; }), 'p.json: dem: missing (expected an object)'],
    ['a missing sha256', mutate((p) => { delete p.dem.sha256; }), 'p.json: dem.sha256: missing (expected a string)'],
    ['a short sha256', mutate((p) => { p.dem.sha256 = 'abc'; }), /^p\.json: dem\.sha256: expected 64 lower-case hexadecimal/],
    ['a missing handle id', mutate((p) => { delete p.handles[1].id; }), 'p.json: handles[1].id: missing (expected a string)'],
    ['an empty handle id', mutate((p) => { p.handles[1].id = ''; }), 'p.json: handles[1].id: must not be empty'],
    ['a bad kind', mutate((p) => { p.handles[1].kind = 'spiral'; }), 'p.json: handles[1].kind: expected one of "point", "vertical", "radial", got "spiral"'],
    ['a missing kind', mutate((p) => { delete p.handles[0].kind; }), 'p.json: handles[0].kind: missing (expected one of "point", "vertical", "radial")'],
    ['a radial handle without radius', mutate((p) => { delete p.handles[2].radius; }), 'p.json: handles[2].radius: missing (expected a number)'],
    ['a radial handle without strength', mutate((p) => { delete p.handles[2].strength; }), 'p.json: handles[2].strength: missing (expected a number)'],
    ['a zero radius', mutate((p) => { p.handles[2].radius = 0; }), 'p.json: handles[2].radius: must be a number of metres more than 0.001 and less than 100,000,000'],
    ['strength above the limit', mutate((p) => { p.handles[2].strength = RADIAL_STRENGTH_LIMIT + 0.01; }), `p.json: handles[2].strength: must be a strength from ${-RADIAL_STRENGTH_LIMIT} to ${RADIAL_STRENGTH_LIMIT}`],
    ['strength below the limit', mutate((p) => { p.handles[2].strength = -1; }), `p.json: handles[2].strength: must be a strength from ${-RADIAL_STRENGTH_LIMIT} to ${RADIAL_STRENGTH_LIMIT}`],
    ['radius on a point handle', mutate((p) => { p.handles[0].radius = 10; }), 'p.json: handles[0]: "radius" is allowed only on radial handles'],
    ['an unknown handle field', mutate((p) => { p.handles[0].weight = 10; }), 'p.json: handles[0]: unknown field "weight"'],
    ['duplicate ids', mutate((p) => { p.handles[2].id = 'h1'; }), 'p.json: handles[2].id: duplicate handle id "h1" (also used by handles[0])'],
    ['too many handles', mutate((p) => { p.handles = Array.from({ length: MAX_HANDLES + 1 }, (_, i) => ({ id: `h${i}`, kind: 'point', from: [0, 0, 0], to: [0, 0, 1] })); }), `p.json: handles: too many handles (at most ${MAX_HANDLES})`],
    ['handles not an array', mutate((p) => { p.handles = {}; }), 'p.json: handles: expected an array, got an object'],
    ['a bad method', mutate((p) => { p.deformation.method = 'tps'; }), 'p.json: deformation.method: expected "idw" or "mls"'],
    ['an exponent below 1', mutate((p) => { p.deformation.exponent = 0.5; }), 'p.json: deformation.exponent: must be an IDW exponent from 1 to 10'],
    ['alpha 0', mutate((p) => { p.deformation.alpha = 0; }), 'p.json: deformation.alpha: must be an MLS exponent from 0.1 to 10'],
    ['a negative influence radius', mutate((p) => { p.deformation.influenceRadius = -5; }), /^p\.json: deformation\.influenceRadius: /],
    ['an http source', mutate((p) => { p.dem.source = 'http://example.org/a.tif'; }), /^p\.json: dem\.source: expected "file", "sample:<id>".* or an https:\/\/ URL$/],
    ['a javascript: source', mutate((p) => { p.dem.source = 'javascript:alert(1)'; }), /^p\.json: dem\.source: /],
    ['a data: source', mutate((p) => { p.dem.source = 'data:text/plain,hi'; }), /^p\.json: dem\.source: /],
    ['a file: URL source', mutate((p) => { p.dem.source = 'file:///etc/passwd'; }), /^p\.json: dem\.source: /],
    ['a bad sample id', mutate((p) => { p.dem.source = 'sample:Fuji_1'; }), /^p\.json: dem\.source: /],
    ['an https URL with spaces', mutate((p) => { p.dem.source = 'https://exa mple.org/'; }), /^p\.json: dem\.source: /],
    ['an unknown top-level key', mutate((p) => { p.camera = {}; }), /^p\.json: unknown top-level field "camera" \(format version 1 knows/],
    ['an unknown dem field', mutate((p) => { p.dem.url = 'x'; }), 'p.json: dem: unknown field "url"'],
    ['a huge name', mutate((p) => { p.name = 'x'.repeat(100_000); }), 'p.json: name: too long (at most 200 characters)'],
    ['a huge handle id', mutate((p) => { p.handles[0].id = 'x'.repeat(10_000); }), 'p.json: handles[0].id: too long (at most 64 characters)'],
    ['version 2', mutate((p) => { p.version = 2; }), 'p.json: This project was written by a newer Berann (format version 2); this version reads version 1.'],
    ['version "1"', mutate((p) => { p.version = '1'; }), 'p.json: version: expected 1, got "1"'],
    ['a missing version', mutate((p) => { delete p.version; }), 'p.json: version: expected 1, got nothing'],
    ['the wrong format', mutate((p) => { p.format = 'qgis-project'; }), 'p.json: not a Berann project ("format" must be "berann-project")'],
    ['a JSON array', '[1,2,3]', 'p.json: not a Berann project (expected a JSON object)'],
    ['garbage text', 'GIF89a\u0000\u0001', /^p\.json: not valid JSON \(/],
    ['truncated JSON', JSON.stringify(valid()).slice(0, 60), /^p\.json: not valid JSON \(/],
  ];
  for (const [what, input, expected] of cases) {
    it(what, () => {
      const msg = problem(input);
      if (typeof expected === 'string') expect(msg).toBe(expected);
      else expect(msg).toMatch(expected);
      expect(msg).not.toContain('\n');
      expect(msg.length).toBeLessThan(400);
    });
  }

  it('counts the further problems and lists them all', () => {
    try {
      parseProject(mutate((p) => { p.handles[0].to[0] = 'a'; p.deformation.alpha = -1; }), 'p.json');
      throw new Error('accepted');
    } catch (e) {
      expect((e as Error).message).toMatch(/\(and 1 more problem\)$/);
      expect((e as ProjectError).problems).toHaveLength(2);
    }
  });

  it('a huge text is refused before parsing', () => {
    expect(problem(' '.repeat(17 * 1024 * 1024))).toMatch(/^p\.json: too large for a project file/);
  });

  it('without a source name the message starts with the field', () => {
    expect(() => parseProject(mutate((p) => { p.handles[0].kind = 'x'; }))).toThrow(/^handles\[0\]\.kind: /);
  });
});

// Types: a Project built in code type-checks with the handle kinds as a discriminated union.
const _typed: Project = { format: 'berann-project', version: 1, dem: { name: 'a', sha256: SHA, source: 'file' }, deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null }, handles: [{ id: 'r', kind: 'radial', from: [0, 0, 0], to: [0, 0, 0], radius: 1, strength: 0 }] };
void _typed;
