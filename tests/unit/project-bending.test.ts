import { describe, expect, it } from 'vitest';
import {
  ProjectError, bendingOf, newProject, parseProject, serializeProject, withBending, type Project,
} from '../../src/core/project';
import { decodeProjectLink, encodeProjectLink } from '../../src/core/project/link';
import { BENDING_PRESETS, DEFAULT_BENDING, type Bending } from '../../src/core/bending';

const SHA = 'ab'.repeat(32);

const BERANN: Bending = {
  axis: { direction: 340 },
  curve: [
    { distance: 0, angle: 0 },
    { distance: 9000, angle: -2 },
    { distance: 18000, angle: -10 },
    { distance: 30000, angle: -30 },
  ],
  exaggeration: { foreground: 1, background: 1.5 },
  horizon: { radius: 120000 },
};

function base(): Record<string, any> {
  return {
    format: 'berann-project',
    version: 1,
    name: 'Fuji panorama',
    dem: { name: 'fuji_srtm1_cog.tif', sha256: SHA, source: 'sample:fuji' },
    deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null },
    handles: [{ id: 'h1', kind: 'point', from: [138.7274, 35.3606, 3700], to: [138.73, 35.35, 3900] }],
  };
}

function withSection(b: unknown): Record<string, any> {
  return { ...base(), bending: b };
}

/** A deep copy of BERANN with one change. */
function bent(f: (b: any) => void): Record<string, any> {
  const b = structuredClone(BERANN) as any;
  f(b);
  return withSection(b);
}

function problems(input: unknown): { message: string; problems: string[] } {
  try {
    parseProject(input, 'p.json');
  } catch (e) {
    expect(e).toBeInstanceOf(ProjectError);
    return { message: (e as Error).message, problems: (e as ProjectError).problems };
  }
  throw new Error('parseProject accepted the input');
}

describe('the bending section', () => {
  it('is optional: a project without it is unbent (bendingOf gives DEFAULT_BENDING)', () => {
    const p = parseProject(base());
    expect(p.bending).toBeUndefined();
    expect(bendingOf(p)).toEqual(DEFAULT_BENDING);
    expect(serializeProject(p)).not.toMatch(/bending/);
  });

  it('round-trips through serializeProject with a fixed key order', () => {
    const p = parseProject(withSection(BERANN));
    expect(p.bending).toEqual(BERANN);
    const text = serializeProject(p);
    expect(parseProject(text).bending).toEqual(BERANN);
    expect(serializeProject(parseProject(text))).toBe(text);
    // Keys written in a fixed order, whatever order the input had, and after the handles.
    const shuffled = withSection({
      horizon: { radius: 120000 }, exaggeration: { background: 1.5, foreground: 1 },
      curve: BERANN.curve.map((c) => ({ angle: c.angle, distance: c.distance })), axis: { direction: 340 },
    });
    expect(serializeProject(parseProject(shuffled))).toBe(text);
    const keys = Object.keys(JSON.parse(text));
    expect(keys.indexOf('bending')).toBe(keys.indexOf('handles') + 1);
    expect(Object.keys(JSON.parse(text).bending)).toEqual(['axis', 'curve', 'exaggeration', 'horizon']);
  });

  it('keeps a preset computed for a DEM, and a null horizon', () => {
    for (const name of ['flat', 'berann', 'horizonless'] as const) {
      const b = BENDING_PRESETS[name]({ direction: 12.5, length: 54321 });
      const p = withBending(parseProject(base()), b);
      expect(parseProject(serializeProject(p)).bending).toEqual(b);
    }
  });

  it('withBending sets and removes it', () => {
    const p = parseProject(base());
    const b = withBending(p, BERANN);
    expect(b.bending).toEqual(BERANN);
    expect(p.bending).toBeUndefined();
    expect(withBending(b, null)).toEqual(p);
    expect('bending' in withBending(b, null)).toBe(false);
  });

  const cases: [string, Record<string, any>, string][] = [
    ['an angle beyond 89°', bent((b) => { b.curve[2].angle = 95; }), 'p.json: bending.curve[2].angle: must be an angle from −89° to 89°'],
    ['an angle that is a string', bent((b) => { b.curve[1].angle = '-2'; }), 'p.json: bending.curve[1].angle: must be a number of degrees'],
    ['distances not increasing', bent((b) => { b.curve[3].distance = 18000; }), 'p.json: bending.curve[3].distance: must be greater than the distance of the point before it (18000)'],
    ['a negative distance', bent((b) => { b.curve[0].distance = -5; }), 'p.json: bending.curve[0].distance: must be 0 or more metres from the foreground edge'],
    ['a direction of 360', bent((b) => { b.axis.direction = 360; }), 'p.json: bending.axis.direction: must be an azimuth from 0° up to (not including) 360°'],
    ['an exaggeration of 0', bent((b) => { b.exaggeration.background = 0; }), 'p.json: bending.exaggeration.background: must be a factor from 0.1 to 20'],
    ['a zero horizon radius', bent((b) => { b.horizon.radius = 0; }), 'p.json: bending.horizon.radius: must be more than 0.001 and less than 100,000,000 metres, or null for none'],
    ['a missing horizon', bent((b) => { delete b.horizon; }), 'p.json: bending.horizon: missing (expected an object)'],
    ['an unknown key', bent((b) => { b.curve[0].weight = 2; }), 'p.json: bending.curve[0]: unknown field "weight"'],
    ['too many points', bent((b) => { b.curve = Array.from({ length: 33 }, (_, i) => ({ distance: i * 10, angle: 0 })); }), 'p.json: bending.curve: may have at most 32 points'],
    ['a section that is not an object', withSection([1, 2]), 'p.json: bending: expected an object, got an array'],
  ];
  for (const [what, input, message] of cases) {
    it(`names the field: ${what}`, () => {
      expect(problems(input).message).toBe(message);
    });
  }

  it('lists every bad field', () => {
    const r = problems(bent((b) => { b.curve[1].angle = 100; b.exaggeration.foreground = 50; }));
    expect(r.message).toMatch(/\(and 1 more problem\)$/);
    expect(r.problems).toEqual([
      'bending.curve[1].angle: must be an angle from −89° to 89°',
      'bending.exaggeration.foreground: must be a factor from 0.1 to 20',
    ]);
  });

  it('the unknown-top-level-field message lists bending', () => {
    expect(problems({ ...base(), bend: {} }).message).toMatch(/unknown top-level field "bend" \(format version 1 knows .*deformation, handles, bending, views and the reserved sections view, exaggeration, texture, history\)/);
  });

  it('the reserved exaggeration section stays opaque and is kept', () => {
    const p = parseProject({ ...withSection(BERANN), exaggeration: { preview: 2 } });
    expect(parseProject(serializeProject(p)).exaggeration).toEqual({ preview: 2 });
    expect(parseProject(serializeProject(p)).bending).toEqual(BERANN);
  });
});

describe('shareable links carry the bending section', () => {
  it('encodeProjectLink/decodeProjectLink preserve it exactly', () => {
    const p: Project = withBending(parseProject(base()), BERANN);
    const back = decodeProjectLink(encodeProjectLink(p));
    expect(back.bending).toEqual(BERANN);
    expect(back).toEqual(parseProject(serializeProject(p)));
  });

  it('a link without it decodes to an unbent project', () => {
    const p = newProject({ name: 'fuji_srtm1_cog.tif', sha256: SHA, source: 'sample:fuji' });
    const back = decodeProjectLink(encodeProjectLink(p));
    expect(back.bending).toBeUndefined();
    expect(bendingOf(back)).toEqual(DEFAULT_BENDING);
  });

  it('a link whose bending is invalid is refused as damaged', () => {
    // encodeProjectLink validates, so build the bad project by hand around the validator.
    const p = withBending(parseProject(base()), { ...BERANN, exaggeration: { foreground: 1, background: 99 } });
    expect(() => encodeProjectLink(p)).toThrow(/bending\.exaggeration\.background: must be a factor from 0\.1 to 20/);
  });
});
