/**
 * zod compiles fast object parsers with `new Function` after probing for it with `Function("")`. Under the app's
 * Content-Security-Policy (no 'unsafe-eval', docs/hosting.md) the probe is refused and reported as a violation,
 * so zod is told never to try. Import this module before anything that parses with zod (the app's entry point,
 * the workers that parse projects).
 */
import { z } from 'zod';

z.config({ jitless: true });
