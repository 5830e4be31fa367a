/** Command-line parsing: `--name value`, `--name=value`, boolean flags, positionals; `--` ends the options. */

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
  const out: ParsedArgs = { positionals: [], values: new Map(), flags: new Set() };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    if (a === '--') { out.positionals.push(...argv.slice(i + 1)); break; }
    if (!a.startsWith('-') || a === '-') { out.positionals.push(a); continue; }
    const eq = a.indexOf('=');
    const name = a.startsWith('--') ? a.slice(2, eq > 0 ? eq : undefined) : '';
    const s = name ? spec[name] : undefined;
    if (!s) throw new UsageError(`${command}: unknown option ${eq > 0 ? a.slice(0, eq) : a} (see berann ${command} --help)`);
    if (!s.value) {
      if (eq > 0) throw new UsageError(`${command}: --${name} takes no value`);
      out.flags.add(name);
      continue;
    }
    let v: string | undefined;
    if (eq > 0) v = a.slice(eq + 1);
    else if (i + 1 < argv.length && !(argv[i + 1].startsWith('--') && argv[i + 1].length > 2)) v = argv[++i];
    if (v === undefined || v === '') throw new UsageError(`${command}: --${name} needs a value`);
    if (out.values.has(name)) throw new UsageError(`${command}: --${name} given twice`);
    out.values.set(name, v);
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
