// Bundles src/viewer.js (three.js and the viewer) into one minified script:
//   node build.mjs [OUTFILE]      (default dist/viewer.js)
// CMake runs it to build the script compiled into `auvhunt view`.
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import * as esbuild from 'esbuild';

const here = path.dirname(fileURLToPath(import.meta.url));
const outfile = path.resolve(process.argv[2] || path.join(here, 'dist/viewer.js'));
await esbuild.build({
  entryPoints: [path.join(here, 'src/viewer.js')],
  bundle: true,
  minify: true,
  format: 'iife',
  target: 'es2020',
  legalComments: 'none',
  loader: { '.css': 'text' },
  logLevel: 'warning',
  outfile,
});
