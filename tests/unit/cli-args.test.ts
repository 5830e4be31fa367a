import { describe, expect, it } from 'vitest';
import { parseArgs, UsageError } from '../../src/cli/args';

const SPEC = { out: { value: true }, level: { value: true }, quiet: { value: false } };
const parse = (...argv: string[]) => {
  const a = parseArgs(argv, SPEC, 'export');
  return { positionals: a.positionals, values: Object.fromEntries(a.values), flags: [...a.flags] };
};
const refused = (...argv: string[]) => {
  try { parseArgs(argv, SPEC, 'export'); } catch (e) { expect(e).toBeInstanceOf(UsageError); return (e as Error).message; }
  throw new Error(`${argv.join(' ')} was accepted`);
};

describe('CLI options (node:util parseArgs, our sentences)', () => {
  it('reads values, flags and positionals in any order; -- ends the options', () => {
    expect(parse('a.tif', '--out', 'x.glb', '--quiet', '--level=2')).toEqual({ positionals: ['a.tif'], values: { out: 'x.glb', level: '2' }, flags: ['quiet'] });
    expect(parse('--', '--out', 'x')).toEqual({ positionals: ['--out', 'x'], values: {}, flags: [] });
    // "-" (standard output) and a negative number are values, left to the option's own check.
    expect(parse('--out', '-', '--level', '-1', '-').values).toEqual({ out: '-', level: '-1' });
  });

  it("says what is wrong in the user's words, naming the command", () => {
    expect(refused('--bogus')).toBe('export: unknown option --bogus (see berann export --help)');
    expect(refused('--bogus=1')).toBe('export: unknown option --bogus (see berann export --help)');
    expect(refused('-xq')).toBe('export: unknown option -xq (see berann export --help)');
    expect(refused('--quiet=yes')).toBe('export: --quiet takes no value');
    expect(refused('--out')).toBe('export: --out needs a value');
    expect(refused('--out=')).toBe('export: --out needs a value');
    expect(refused('--out', '--quiet')).toBe('export: --out needs a value');
    expect(refused('--out', 'a', '--out', 'b')).toBe('export: --out given twice');
  });

  it("knows only its own options, not an object's inherited names", () => {
    expect(refused('--constructor')).toBe('export: unknown option --constructor (see berann export --help)');
    expect(refused('--toString=1')).toBe('export: unknown option --toString (see berann export --help)');
  });
});
