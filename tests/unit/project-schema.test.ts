// schema/project.schema.json is generated from the zod schema; this test keeps the two from drifting.
// Regenerate with: BERANN_WRITE_SCHEMA=1 npx vitest run tests/unit/project-schema.test.ts
import { describe, expect, it } from 'vitest';
import { readFileSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { z } from 'zod';
import { projectJsonSchemaText } from '../../src/core/project/json-schema';
import { parseProject } from '../../src/core/project';

const schemaPath = fileURLToPath(new URL('../../schema/project.schema.json', import.meta.url));
const docsPath = fileURLToPath(new URL('../../docs/project-format.md', import.meta.url));

if (process.env.BERANN_WRITE_SCHEMA === '1') writeFileSync(schemaPath, projectJsonSchemaText());

/** The JSON examples in docs/project-format.md (```json blocks). */
function docExamples(): unknown[] {
  const md = readFileSync(docsPath, 'utf8');
  return [...md.matchAll(/```json\n([\s\S]*?)```/g)].map((m) => JSON.parse(m[1]));
}

describe('schema/project.schema.json', () => {
  it('equals the schema generated from the zod definition', () => {
    expect(readFileSync(schemaPath, 'utf8')).toBe(projectJsonSchemaText());
  });

  const committed = JSON.parse(readFileSync(schemaPath, 'utf8'));
  const fromJson = z.fromJSONSchema(committed);

  it('is draft 2020-12 and strict at the top level', () => {
    expect(committed.$schema).toBe('https://json-schema.org/draft/2020-12/schema');
    expect(committed.additionalProperties).toBe(false);
    expect(committed.required).toEqual(expect.arrayContaining(['format', 'version', 'dem', 'deformation', 'handles']));
  });

  it('validates the documented examples, which parseProject also accepts', () => {
    const examples = docExamples();
    expect(examples.length).toBeGreaterThanOrEqual(1);
    for (const ex of examples) {
      expect(fromJson.safeParse(ex).success).toBe(true);
      expect(() => parseProject(ex, 'docs example')).not.toThrow();
    }
  });

  it('rejects what the format rejects structurally', () => {
    const ex = docExamples()[0] as Record<string, any>;
    const bad = [
      { ...ex, version: 2 },
      { ...ex, extra: {} },
      { ...ex, handles: [{ ...ex.handles[0], kind: 'spiral' }] },
      { ...ex, handles: [{ id: 'r', kind: 'radial', from: [0, 0, 0], to: [0, 0, 0] }] },
      { ...ex, handles: [{ id: 'p', kind: 'point', from: [0, 0, 0], to: [0, 0, 0], radius: 4 }] },
      { ...ex, dem: { ...ex.dem, source: 'http://example.org/x.tif' } },
      { ...ex, deformation: { ...ex.deformation, exponent: 0 } },
    ];
    for (const b of bad) {
      expect(fromJson.safeParse(b).success).toBe(false);
      expect(() => parseProject(b)).toThrow();
    }
  });
});
