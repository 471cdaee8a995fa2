// The glb of every shared directed pair (../shared/models/pairs, each reversed too) passes the Khronos
// glTF-Validator with 0 errors and 0 warnings; prints each file's size, key frames, key error and export
// time. The quantized file (KHR_mesh_quantization) is checked on spot -> cow, or on every pair with
// MM_GLB_QUANTIZE_ALL=1; MM_GLB_KEYS="3 5 9" writes those key counts too. Exits 77 (skipped) when the
// shared models are missing.
import { execFileSync } from 'node:child_process';
import { existsSync, readdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { Checks, cli, tempDir } from './serve_util.mjs';
import { validateGlb } from './validate_glb.mjs';

const shared = process.env.MM_SHARED_MODELS || '../shared/models';
if (!existsSync(join(shared, 'pairs'))) {
  console.log(`skipped: no ${shared}/pairs`);
  process.exit(77);
}
const checks = new Checks();
const tmp = tempDir('mm-glb-pairs-');
const keysList = (process.env.MM_GLB_KEYS || '').split(/\s+/).filter(Boolean);

for (const file of readdirSync(join(shared, 'pairs')).filter((f) => f.endsWith('.json')).sort()) {
  const pair = JSON.parse(readFileSync(join(shared, 'pairs', file), 'utf8'));
  for (const reverse of [false, true]) {
    const [src, tgt] = reverse ? [pair.target, pair.source] : [pair.source, pair.target];
    const features = join(tmp, `${src}-${tgt}.json`);
    writeFileSync(features, JSON.stringify({
      pairs: pair.pairs.map((p) => ({ name: p.name, source: reverse ? p.target : p.source, target: reverse ? p.source : p.target })),
    }));
    const name = `${src} -> ${tgt}`;
    const variants = [['none', '']];
    if (process.env.MM_GLB_QUANTIZE_ALL || file === 'spot-cow.json') variants.push(['quantize', '']);
    for (const k of keysList) variants.push(['none', k]);
    for (const [compression, keys] of variants) {
      const out = join(tmp, `${src}-${tgt}-${compression}-${keys}`);
      const args = ['morph', join(shared, src), join(shared, tgt), '--features', features, '--frames', '0',
                    '--error-samples', '0', '--glb-compression', compression, '-o', out];
      if (keys) args.push('--glb-keys', keys);
      execFileSync(cli, args, { stdio: ['ignore', 'ignore', 'inherit'] });
      const glb = JSON.parse(readFileSync(join(out, 'report.json'), 'utf8')).glb;
      const v = await validateGlb(join(out, 'morph.glb'));
      console.log(v.line);
      checks.ok(v.errors === 0 && v.warnings === 0,
                `${name} (${compression}${keys ? `, ${keys} keys` : ''}): ${(glb.bytes / 1e6).toFixed(2)} MB, ` +
                `${glb.keys} keys, key error ${(100 * glb.key_error_relative).toFixed(3)}% of the diagonal, ` +
                `export ${glb.seconds.toFixed(2)} s: 0 validator errors and warnings`);
    }
  }
}
checks.finish();
