// npm run check:clients: opens what the CLI writes in the programs cartographers use, where they are installed:
// GDAL (gdalinfo) for the displacement and deformed-DEM GeoTIFFs, Blender (headless) for the GLB. Not part of
// `npm test`, since neither program comes with npm; run it on a machine that has them (Debian: `apt-get install
// gdal-bin blender`). Exits 1 when a program reads something other than what Berann meant to write, 0 otherwise
// (a missing program is reported as skipped).
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const dem = join(root, '..', 'shared', 'data', 'samples', 'fuji_srtm1_cog.tif');
const project = join(root, 'bench', 'fuji-71.json');
const dir = mkdtempSync(join(tmpdir(), 'berann-clients-'));
const failures = [];
const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) failures.push(what); };
const run = (cmd, args) => spawnSync(cmd, args, { encoding: 'utf8', maxBuffer: 1 << 28 });
const has = (cmd) => run('sh', ['-c', `command -v ${cmd}`]).status === 0;
const berann = (...args) => {
  const r = run(process.execPath, [join(root, 'bin', 'berann.js'), 'export', dem, '--project', project, ...args]);
  if (r.status !== 0) throw new Error(`berann export ${args.join(' ')} failed:\n${r.stderr}`);
};

try {
  if (has('gdalinfo')) {
    const info = (f, ...o) => JSON.parse(run('gdalinfo', ['-json', ...o, f]).stdout);
    const src = info(dem);
    for (const [format, bands] of [['displacement', 3], ['dem', 1]]) {
      const whole = join(dir, `${format}.tif`), windowed = join(dir, `${format}-windowed.tif`);
      berann('--out', whole, '--format', format);
      berann('--out', windowed, '--format', format, '--window-rows', '200');
      const a = info(whole, '-checksum'), b = info(windowed, '-checksum');
      check(a.driverShortName === 'GTiff' && a.bands.length === bands, `GDAL reads the ${format} GeoTIFF: ${a.bands.length} band(s)`);
      check(a.size.join() === src.size.join(), `${format}: size ${a.size.join(' × ')} equals the DEM's`);
      check(a.geoTransform.every((v, i) => Math.abs(v - src.geoTransform[i]) < 1e-12), `${format}: geotransform equals the DEM's`);
      check(a.coordinateSystem.wkt === src.coordinateSystem.wkt, `${format}: CRS equals the DEM's`);
      check(a.bands.every((x) => Number.isFinite(x.noDataValue)), `${format}: every band has a nodata value`);
      check(b.bands[0].block.join() === '512,512', `${format} --window-rows: tiled in 512² blocks`);
      check(a.bands.every((x, i) => x.checksum === b.bands[i].checksum),
        `${format}: the windowed (tiled) export has the whole export's checksums (${a.bands.map((x) => x.checksum).join(', ')})`);
    }
  } else console.log('skip GDAL: gdalinfo is not installed');

  if (has('blender')) {
    const glb = join(dir, 'fuji.glb');
    berann('--out', glb, '--level', '2');
    // The GLB's own numbers: vertex count and the POSITION bounds, glTF frame (x east, y up, z south).
    const bytes = readFileSync(glb), json = JSON.parse(bytes.subarray(20, 20 + bytes.readUInt32LE(12)).toString());
    const positions = json.meshes.flatMap((m) => m.primitives.map((p) => json.accessors[p.attributes.POSITION]));
    const count = positions.reduce((s, a) => s + a.count, 0);
    const min = [0, 1, 2].map((i) => Math.min(...positions.map((a) => a.min[i])));
    const max = [0, 1, 2].map((i) => Math.max(...positions.map((a) => a.max[i])));
    const script = join(dir, 'import.py');
    writeFileSync(script, `import sys, json, numpy, bpy, mathutils
if not hasattr(numpy, 'bool'): numpy.bool = bool  # Blender 3.4's importer with NumPy >= 1.24 (Debian 12)
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=sys.argv[-1])
ms = [o for o in bpy.context.scene.objects if o.type == 'MESH']
pts = [o.matrix_world @ mathutils.Vector(c) for o in ms for c in o.bound_box]
print('BERANN' + json.dumps({'verts': sum(len(o.data.vertices) for o in ms), 'uv': all(len(o.data.uv_layers) > 0 for o in ms),
  'min': [min(p[i] for p in pts) for i in range(3)], 'max': [max(p[i] for p in pts) for i in range(3)]}))
`);
    const r = run('blender', ['-b', '--factory-startup', '--python', script, '--', glb]);
    const line = r.stdout.split('\n').find((l) => l.startsWith('BERANN'));
    check(!!line, `Blender ${run('blender', ['-v']).stdout.split('\n')[0].replace(/^Blender /, '')} imports the GLB`);
    if (line) {
      const got = JSON.parse(line.slice(6));
      check(got.verts === count, `Blender: ${got.verts} vertices, the GLB's ${count}`);
      check(got.uv, 'Blender: the mesh has its texture coordinates');
      // Blender turns glTF's Y-up into Z-up: (x, y, z) → (x, −z, y).
      const want = { min: [min[0], -max[2], min[1]], max: [max[0], -min[2], max[1]] };
      const close = (a, b) => a.every((v, i) => Math.abs(v - b[i]) < 0.01);
      check(close(got.min, want.min) && close(got.max, want.max),
        `Blender: bounds east ${got.min[0].toFixed(0)}…${got.max[0].toFixed(0)} m, north ${got.min[1].toFixed(0)}…${got.max[1].toFixed(0)} m, up ${got.min[2].toFixed(0)}…${got.max[2].toFixed(0)} m, as the GLB says`);
    }
  } else console.log('skip Blender: blender is not installed');
} finally {
  rmSync(dir, { recursive: true, force: true });
}
if (failures.length) { console.error(`berann: ${failures.length} client check(s) failed`); process.exit(1); }
