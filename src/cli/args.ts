/**
 * Command-line parsing with node:util's parseArgs: `--name value`, `--name=value`, boolean flags, positionals; `--`
 * ends the options. parseArgs does the splitting (its tokens); what it would report in Node's words (an unknown
 * option, a flag given a value, a missing value, an option given twice) is checked here and said in ours.
 */
import { parseArgs as parseTokens } from 'node:util';

export class UsageError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'UsageError';
  }
}

export interface OptionSpec {
  /** Whether the option takes a value (`--out x.glb`) or is a flag (`--quiet`). */
  value: boolean;
}

export interface ParsedArgs {
  positionals: string[];
  values: Map<string, string>;
  flags: Set<string>;
}

export function parseArgs(argv: readonly string[], spec: Record<string, OptionSpec>, command: string): ParsedArgs {
  const options = Object.fromEntries(Object.entries(spec).map(([name, s]) => [name, { type: s.value ? 'string' as const : 'boolean' as const }]));
  // Not strict: its errors are Node's sentences; the tokens let us say what is wrong in the user's words.
  const { tokens } = parseTokens({ args: [...argv], options, strict: false, allowPositionals: true, tokens: true });
  const out: ParsedArgs = { positionals: [], values: new Map(), flags: new Set() };
  for (const t of tokens) {
    if (t.kind === 'positional') { out.positionals.push(t.value); continue; }
    if (t.kind === 'option-terminator') continue;
    // Own names only: `--constructor` is not an option because every object has one.
    const s = t.rawName.startsWith('--') && Object.hasOwn(spec, t.name) ? spec[t.name] : undefined;
    if (!s) {
      // As typed (a group of short options such as -xy is one unknown option, not its first letter).
      const a = argv[t.index], eq = a.indexOf('=');
      throw new UsageError(`${command}: unknown option ${eq > 0 ? a.slice(0, eq) : a} (see berann ${command} --help)`);
    }
    if (!s.value) {
      if (t.inlineValue) throw new UsageError(`${command}: --${t.name} takes no value`);
      out.flags.add(t.name);
      continue;
    }
    // parseArgs takes the next argument whatever it is; another long option there means this one's value is missing
    // (`--out --quiet`), while "-" (stdout) and a negative number are values.
    const v = t.inlineValue === false && t.value !== undefined && t.value.startsWith('--') && t.value.length > 2 ? undefined : t.value;
    if (v === undefined || v === '') throw new UsageError(`${command}: --${t.name} needs a value`);
    if (out.values.has(t.name)) throw new UsageError(`${command}: --${t.name} given twice`);
    out.values.set(t.name, v);
  }
  return out;
}

/** A whole number in [min, max] from an option value. */
export function intOption(command: string, name: string, v: string | undefined, min: number, max: number): number | undefined {
  if (v === undefined) return undefined;
  const n = /^[0-9]+$/.test(v) ? Number(v) : NaN;
  if (!Number.isSafeInteger(n) || n < min || n > max) throw new UsageError(`${command}: --${name} must be a whole number from ${min} to ${max}, not "${v.slice(0, 40)}"`);
  return n;
}
