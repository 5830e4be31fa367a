import { z } from 'zod';
import { projectSchema } from './schema';

/** The JSON Schema (draft 2020-12) of the project format, as committed in schema/project.schema.json.
 *  Refinements zod cannot express (unique handle ids, URL parsing, strictly increasing bending distances) are checked by parseProject only. */
export function projectJsonSchema(): Record<string, unknown> {
  return z.toJSONSchema(projectSchema, { target: 'draft-2020-12', io: 'input' }) as Record<string, unknown>;
}

export function projectJsonSchemaText(): string {
  return JSON.stringify(projectJsonSchema(), null, 2) + '\n';
}
