import type { z } from 'zod';
import { RESERVED_SECTIONS } from './schema';

/** A project file we refuse. The message is for the user: it names the file and the field, never a stack trace. */
export class ProjectError extends Error {
  /** Every problem found, each as "field: problem". */
  readonly problems: string[];
  constructor(message: string, problems: string[] = []) {
    super(message);
    this.name = 'ProjectError';
    this.problems = problems;
  }
}

/** `handles[3].to[1]`, or `(top level)` for the root. */
export function fieldPath(path: readonly PropertyKey[]): string {
  let s = '';
  for (const k of path) s += typeof k === 'number' ? `[${k}]` : s === '' ? String(k) : `.${String(k)}`;
  return s;
}

function describeValue(v: unknown): string {
  if (v === undefined) return 'nothing';
  if (v === null) return 'null';
  if (Array.isArray(v)) return 'an array';
  if (typeof v === 'object') return 'an object';
  if (typeof v === 'string') return 'a string';
  if (typeof v === 'number') return Number.isFinite(v) ? 'a number' : 'a non-finite number';
  return `a ${typeof v}`;
}

const TYPE_NAMES: Record<string, string> = {
  number: 'a number', string: 'a string', array: 'an array', object: 'an object', boolean: 'true or false',
  null: 'null', record: 'an object', tuple: 'an array',
};

const HANDLE_KEYS_RADIAL_ONLY = new Set(['radius', 'strength']);

function ownWording(issue: z.core.$ZodIssue & { input?: unknown }): boolean {
  if (issue.code === 'too_small' || issue.code === 'too_big' || issue.code === 'custom') return true;
  return issue.code === 'invalid_type' && issue.expected === 'number' && issue.input !== undefined && typeof issue.input !== 'number';
}

/** One zod issue as a plain sentence that names the field. */
export function describeIssue(issue: z.core.$ZodIssue & { input?: unknown }): string {
  const field = fieldPath(issue.path);
  const at = (msg: string) => (field ? `${field}: ${msg}` : msg);
  // The bending schema and the bounds in schema.ts word their own limits (in degrees, metres, factors); generic
  // wording would lose the unit. zod's own messages start "Too big", "Too small" or "Invalid".
  if ((issue.path[0] === 'bending' || !/^(Too (big|small)|Invalid)\b/.test(issue.message)) && ownWording(issue)) return at(issue.message);
  switch (issue.code) {
    case 'invalid_type': {
      const expected = TYPE_NAMES[issue.expected] ?? issue.expected;
      if (issue.input === undefined) return at(`missing (expected ${expected})`);
      if (typeof issue.input === 'number' && issue.expected === 'number') return at('expected a finite number');
      return at(`expected ${expected}, got ${describeValue(issue.input)}`);
    }
    case 'unrecognized_keys': {
      const keys = issue.keys.map((k) => `"${k}"`).join(', ');
      if (issue.path.length === 0) {
        return `unknown top-level field${issue.keys.length > 1 ? 's' : ''} ${keys} (format version 1 knows format, version, name, dem, deformation, handles, bending, views and the reserved sections ${RESERVED_SECTIONS.join(', ')})`;
      }
      const isHandle = issue.path.length === 2 && issue.path[0] === 'handles';
      if (isHandle && issue.keys.every((k) => HANDLE_KEYS_RADIAL_ONLY.has(k))) return at(`${keys} is allowed only on radial handles`);
      return at(`unknown field${issue.keys.length > 1 ? 's' : ''} ${keys}`);
    }
    case 'invalid_value':
      return at(`expected ${issue.values.map((v) => JSON.stringify(v)).join(' or ')}`);
    case 'invalid_union':
      if ('discriminator' in issue && issue.discriminator) {
        const opts = ((issue as { options?: unknown[] }).options ?? []).map((v) => JSON.stringify(v)).join(', ');
        const got = (issue.input as Record<string, unknown> | undefined)?.[issue.discriminator as string];
        return at(got === undefined ? `missing (expected one of ${opts})` : `expected one of ${opts}, got ${JSON.stringify(got).slice(0, 40)}`);
      }
      return at('does not match any allowed form');
    case 'too_big': {
      const m = Number(issue.maximum);
      if (issue.origin === 'string') return at(`too long (at most ${m} characters)`);
      if (issue.origin === 'array') return at(field === 'handles' ? `too many handles (at most ${m})` : `too many items (expected ${m})`);
      return at(`must be ${issue.inclusive ? 'at most' : 'less than'} ${m}`);
    }
    case 'too_small': {
      const m = Number(issue.minimum);
      if (issue.origin === 'string') return at(m <= 1 ? 'must not be empty' : `too short (at least ${m} characters)`);
      if (issue.origin === 'array') return at(`too few items (expected ${m})`);
      return at(`must be ${issue.inclusive ? 'at least' : 'greater than'} ${m}`);
    }
    case 'invalid_format':
      return at(issue.message);
    default:
      return at(issue.message);
  }
}
