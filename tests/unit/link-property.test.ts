import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { newProject, type Project, type ProjectHandle } from '../../src/core/project';
import { LinkError, decodeProjectLink, encodeProjectLink } from '../../src/core/project/link';

const coord = fc.double({ noNaN: true, noDefaultInfinity: true, min: -1e7, max: 1e7 });
// Elevations are bounded to ±100 km by the schema.
const vec3 = fc.tuple(coord, coord, fc.double({ noNaN: true, noDefaultInfinity: true, min: -1e5, max: 1e5 }));
const handle = (id: string): fc.Arbitrary<ProjectHandle> =>
  fc.oneof(
    fc.record({ id: fc.constant(id), kind: fc.constantFrom('point' as const, 'vertical' as const), from: vec3, to: vec3 }),
    fc.record({
      id: fc.constant(id), kind: fc.constant('radial' as const), from: vec3, to: vec3,
      radius: fc.double({ min: 1e-2, max: 1e6, noNaN: true }), strength: fc.double({ min: -0.9, max: 0.9, noNaN: true }),
    }),
  );

const projectArb: fc.Arbitrary<Project> = fc
  .record({
    // The schema refuses control characters in names.
    name: fc.option(fc.string({ unit: 'grapheme', maxLength: 60 }).filter((s) => !/[\u0000-\u001f\u007f-\u009f]/.test(s)), { nil: undefined }),
    sha: fc.stringMatching(/^[0-9a-f]{64}$/),
    source: fc.constantFrom('file', 'sample:fuji', 'https://example.org/d.tif'),
    n: fc.integer({ min: 0, max: 12 }),
    exponent: fc.double({ min: 1, max: 8, noNaN: true }),
    view: fc.option(fc.record({ exaggeration: fc.double({ min: 0.1, max: 20, noNaN: true }), fov: fc.integer({ min: 5, max: 120 }), viewMode: fc.constantFrom('perspective' as const, 'map' as const, 'split' as const), level: fc.nat(8) }, { requiredKeys: [] }), { nil: undefined }),
    // A reserved section stays free-form.
    opaque: fc.option(fc.dictionary(fc.string({ maxLength: 8 }), fc.oneof(fc.double({ noNaN: true, noDefaultInfinity: true }), fc.string(), fc.boolean())), { nil: undefined }),
  })
  .chain(({ name, sha, source, n, exponent, view, opaque }) =>
    fc.tuple(...Array.from({ length: n }, (_, i) => handle(`h${i}`))).map((handles) => {
      const p = newProject({ name: 'dem.tif', sha256: sha, source }, name);
      const out: Project = { ...p, deformation: { ...p.deformation, exponent }, handles };
      if (view) out.view = view;
      if (opaque) out.exaggeration = opaque;
      return out;
    }),
  );

describe('project links (properties)', () => {
  it('every valid project comes back equal', () => {
    fc.assert(fc.property(projectArb, (p) => {
      // JSON has no -0: the project file format writes it as 0, and so does a link.
      const expected = JSON.parse(JSON.stringify(p));
      expect(decodeProjectLink(encodeProjectLink(p))).toEqual(expected);
    }), { numRuns: 150 });
  });

  it('a changed or removed character never yields a different project', () => {
    fc.assert(fc.property(projectArb, fc.nat(), fc.nat(), fc.boolean(), (p, at, by, remove) => {
      const link = encodeProjectLink(p);
      const i = 3 + (at % (link.length - 3));
      const alphabet = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_';
      const replacement = alphabet[(alphabet.indexOf(link[i]) + 1 + (by % 63)) % 64];
      const bad = link.slice(0, i) + (remove ? '' : replacement) + link.slice(i + 1);
      try {
        const q = decodeProjectLink(bad);
        // Only the unused low bits of the last character may change without effect.
        expect(q).toEqual(JSON.parse(JSON.stringify(p)));
      } catch (e) {
        expect(e).toBeInstanceOf(LinkError);
      }
    }), { numRuns: 300 });
  });

  it('arbitrary text is refused with a LinkError, never anything else', () => {
    fc.assert(fc.property(fc.oneof(fc.string(), fc.string().map((s) => `#p=b1.${s}`), fc.base64String().map((s) => `b1.${s.replace(/[+/=]/g, '')}`)), (s) => {
      try {
        decodeProjectLink(s);
      } catch (e) {
        expect(e).toBeInstanceOf(LinkError);
      }
    }), { numRuns: 300 });
  });
});
