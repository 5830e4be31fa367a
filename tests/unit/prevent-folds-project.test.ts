// deformation.preventFolds (issue #9): optional in project format v1, default false; it round-trips through
// parseProject/serializeProject, the JSON Schema and shareable links, and paramsOf hands it to the deformation.
import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { z } from 'zod';
import { newProject, paramsOf, parseProject, serializeProject, withHandles, type Project } from '../../src/core/project';
import { decodeProjectLink, encodeProjectLink } from '../../src/core/project/link';

const SHA = 'cd'.repeat(32);
const schemaPath = fileURLToPath(new URL('../../schema/project.schema.json', import.meta.url));

function project(preventFolds?: boolean): Project {
  const p = withHandles(newProject({ name: 'fuji_srtm1_cog.tif', sha256: SHA, source: 'sample:fuji' }, 'Fuji'), [
    { id: 'a', kind: 'point', from: [138.7, 35.36, 3000], to: [138.75, 35.36, 3000] },
  ]);
  return preventFolds === undefined ? p : { ...p, deformation: { ...p.deformation, preventFolds } };
}

describe('deformation.preventFolds', () => {
  it('is optional and defaults to false', () => {
    const p = parseProject(serializeProject(project()));
    expect(p.deformation.preventFolds).toBeUndefined();
    expect(paramsOf(p).preventFolds).toBe(false);
  });

  it('round-trips through serializeProject and parseProject', () => {
    const text = serializeProject(project(true));
    expect(JSON.parse(text).deformation).toEqual({ method: 'idw', exponent: 2, alpha: 1, influenceRadius: null, preventFolds: true });
    const back = parseProject(text, 'p.json');
    expect(back.deformation.preventFolds).toBe(true);
    expect(paramsOf(back)).toMatchObject({ preventFolds: true });
    expect(serializeProject(back)).toBe(text);
  });

  it('is written only when on, so older projects keep their bytes', () => {
    expect(serializeProject(project(false))).toBe(serializeProject(project()));
    expect(serializeProject(project(false))).not.toMatch(/preventFolds/);
    // An explicit false is accepted on reading.
    const explicit = JSON.parse(serializeProject(project()));
    explicit.deformation.preventFolds = false;
    expect(paramsOf(parseProject(explicit)).preventFolds).toBe(false);
  });

  it('must be a boolean', () => {
    for (const bad of [1, 'true', null, {}]) {
      const v = JSON.parse(serializeProject(project()));
      v.deformation.preventFolds = bad;
      expect(() => parseProject(v, 'p.json')).toThrow(/p\.json: deformation\.preventFolds/);
    }
  });

  it('is in the committed JSON Schema, which accepts a boolean and refuses anything else', () => {
    const committed = JSON.parse(readFileSync(schemaPath, 'utf8'));
    expect(committed.properties.deformation.properties.preventFolds.type).toBe('boolean');
    expect(committed.properties.deformation.required).not.toContain('preventFolds');
    const fromJson = z.fromJSONSchema(committed);
    const on = JSON.parse(serializeProject(project(true)));
    expect(fromJson.safeParse(on).success).toBe(true);
    expect(fromJson.safeParse({ ...on, deformation: { ...on.deformation, preventFolds: 'yes' } }).success).toBe(false);
  });

  it('round-trips through a shareable link', () => {
    for (const v of [true, false, undefined]) {
      const back = decodeProjectLink(encodeProjectLink(project(v)));
      expect(paramsOf(back).preventFolds).toBe(v === true);
      expect(back.deformation.preventFolds).toBe(v === true ? true : undefined);
    }
  });
});
