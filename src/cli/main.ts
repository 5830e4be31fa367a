/**
 * The `berann` command line (docs/cli.md). bin/berann.js calls main(); scripts/build-cli.mjs bundles this file.
 * Errors reach the user as one line, `berann: <file>: <problem>`, with exit status 1 (failed work) or 2 (bad usage).
 */
import { UsageError } from './args';
import { exportCommand } from './export';
import { MAIN_HELP } from './help';
import { infoCommand } from './info';
import { printable } from './terminal';
import { version } from './version';
import { registerNodeDecoders } from '../node/codecs';

function oneLine(s: string): string {
  return s.replace(/\s*\n\s*/g, ' ').trim();
}

function reportRss(): void {
  if (process.env.BERANN_REPORT_RSS === '1') process.stderr.write(`maxRSS ${process.resourceUsage().maxRSS}\n`);
}

export async function main(argv: string[]): Promise<number> {
  // Every command reads Deflate GeoTIFFs with node:zlib rather than geotiff.js's JavaScript inflate (src/node/codecs.ts).
  registerNodeDecoders();
  let code: number;
  try {
    code = await run(argv);
  } catch (e) {
    if (process.env.BERANN_DEBUG === '1' && e instanceof Error && e.stack) process.stderr.write(`${e.stack}\n`);
    const msg = e instanceof Error ? e.message : String(e);
    // The message can quote a file name, a project's name or a handle id: never raw control characters.
    process.stderr.write(`berann: ${printable(oneLine(msg)) || 'failed'}\n`);
    code = e instanceof UsageError ? 2 : 1;
  }
  reportRss();
  return code;
}

async function run(argv: string[]): Promise<number> {
  const [cmd, ...rest] = argv;
  switch (cmd) {
    case undefined:
      process.stderr.write(MAIN_HELP);
      return 2;
    case '--help': case '-h': case 'help':
      process.stdout.write(MAIN_HELP);
      return 0;
    case '--version': case '-v': case 'version':
      process.stdout.write(`berann ${version}\n`);
      return 0;
    case 'info':
      return infoCommand(rest.map((a) => (a === '-h' ? '--help' : a)));
    case 'export':
      return exportCommand(rest.map((a) => (a === '-h' ? '--help' : a)));
    default:
      throw new UsageError(`unknown command "${cmd.slice(0, 40)}" (commands: info, export; see berann --help)`);
  }
}
