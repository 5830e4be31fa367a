// The `berann` command line. Returns the process exit code.
export async function main(argv: string[]): Promise<number> {
  process.stderr.write(`usage: berann <info|export> …\n`);
  return argv.length === 0 ? 2 : 2;
}
