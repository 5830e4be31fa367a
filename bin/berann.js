#!/usr/bin/env node
// `npx berann`: builds the CLI bundle on first use (or when sources changed), then runs it.
import { ensureNodeModules, ensureCliBuilt, root } from '../scripts/ensure.mjs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';

ensureNodeModules();
ensureCliBuilt();
const { main } = await import(pathToFileURL(join(root, 'dist/cli/berann.mjs')).href);
process.exitCode = await main(process.argv.slice(2));
