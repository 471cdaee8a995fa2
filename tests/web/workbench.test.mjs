// The workbench in real headless Chromium (Debian's, driven by playwright-core) against `metamorph serve`
// started here: upload Spot and the generated octopus, click 4 feature pairs, save the features JSON and
// check it holds the clicked vertices, run, wait for `ready`, set t = 0.5, screenshot the player and
// check it is not blank and that no console error occurred. Then the glb the page plays, read back by
// three.js's GLTFLoader at weight 1 (and 0), matches meta_target.obj (meta_source.obj) to float
// precision, and passes the Khronos glTF-Validator. Screenshots go to $MM_ARTIFACTS (bench-results/workbench).
import { execFileSync } from 'node:child_process';
import { copyFileSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { chromium } from 'playwright-core';
import { Checks, cli, startServer, tempDir } from './serve_util.mjs';
import { validateGlb } from './validate_glb.mjs';

const checks = new Checks();
const artifacts = resolve(process.env.MM_ARTIFACTS || 'bench-results/workbench');
mkdirSync(artifacts, { recursive: true });
const tmp = tempDir('mm-workbench-');
const spot = resolve('tests/data/models/spot.obj');
const octopus = join(tmp, 'octopus.obj');
// At its lowest resolution (27k vertices, a quarter of the default): the page does the same work, and the
// morph it waits for takes a quarter of the time.
execFileSync(cli, ['generate', 'octopus', '--resolution', '64', '-o', octopus], { stdio: 'inherit' });

const server = await startServer(['--root', tmp]);
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
         '--disable-component-update', '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const errors = [];
let page = null;
try {
  const context = await browser.newContext({ viewport: { width: 1400, height: 900 }, acceptDownloads: true });
  page = await context.newPage();
  page.on('console', (m) => m.type() === 'error' && errors.push(m.text()));
  page.on('pageerror', (e) => errors.push(e.message));
  const byId = (id) => page.locator(`[data-testid="${id}"]`);
  await page.goto(server.url + '/');

  // 1. Upload both models.
  await byId('source-file').setInputFiles(spot);
  await page.waitForFunction(() => /valid/.test(document.getElementById('source-info').textContent), null, { timeout: 60000 });
  await byId('target-file').setInputFiles(octopus);
  await page.waitForFunction(() => /valid/.test(document.getElementById('target-info').textContent), null, { timeout: 120000 });
  checks.ok(true, 'spot.obj and octopus.obj uploaded and validated');

  // 2. Click 4 pairs, source then target: points around each view's centre (a click that misses the
  // model, picking nothing, moves on to the next point).
  const offsets = [[0, 0], [0.3, 0.1], [-0.3, -0.1], [0.1, 0.4], [-0.1, -0.35], [0.5, 0], [-0.5, 0.15],
                   [0.2, -0.55], [-0.6, -0.3], [0.6, 0.35], [0.15, 0.15], [-0.15, 0.25]];
  const next = { source: 0, target: 0 };
  const clickUntil = async (side, picked) => {
    const box = await byId(`${side}-view`).boundingBox();
    while (next[side] < offsets.length) {
      const [ox, oy] = offsets[next[side]++];
      const unit = 0.2 * Math.min(box.width, box.height);
      const x = box.x + box.width / 2 + ox * unit, y = box.y + box.height / 2 + oy * unit;
      await page.mouse.click(x, y);
      const vertex = picked(await page.evaluate(() => window.metamorph.pairs()));
      if (vertex !== null && vertex !== undefined) return { x, y, vertex };
    }
    throw new Error(`no click on the ${side} view picked a vertex`);
  };
  const clicks = { source: [], target: [] };
  for (let i = 0; i < 4; i++) {
    clicks.source.push(await clickUntil('source', (p) => (p.length === i + 1 ? p[i].source : null)));
    clicks.target.push(await clickUntil('target', (p) => p[i].target));
  }
  const count = Number(await byId('pair-count').textContent());
  const pairs = await page.evaluate(() => window.metamorph.pairs());
  checks.ok(count === 4, 'pair-count reads 4 after 4 source and 4 target clicks', `reads ${count}: ${JSON.stringify(pairs)}`);
  // Each picked vertex is under its click: project it with the view's camera.
  for (const side of ['source', 'target']) {
    for (const c of clicks[side]) {
      const at = await page.evaluate(([s, v]) => window.metamorph.screenOf(s, v), [side, c.vertex]);
      const d = Math.hypot(at[0] - c.x, at[1] - c.y);
      checks.ok(d < 20, `${side} vertex ${c.vertex} lies under its click`, `${d.toFixed(1)} px away`);
    }
  }

  // 3. Save the features JSON; it holds those vertices.
  const [download] = await Promise.all([page.waitForEvent('download'), byId('save-features').click()]);
  const saved = JSON.parse(readFileSync(await download.path(), 'utf8'));
  writeFileSync(join(artifacts, 'features.json'), JSON.stringify(saved, null, 2));
  const want = pairs.map((p) => [p.source, p.target]);
  const got = (saved.pairs || []).map((p) => [p.source, p.target]);
  checks.ok(JSON.stringify(got) === JSON.stringify(want) && got.length === 4,
            'saved features.json holds the 4 clicked vertex pairs', `${JSON.stringify(got)} vs ${JSON.stringify(want)}`);
  checks.ok(JSON.stringify(clicks.source.map((c) => c.vertex)) === JSON.stringify(want.map((p) => p[0])) &&
            JSON.stringify(clicks.target.map((c) => c.vertex)) === JSON.stringify(want.map((p) => p[1])),
            'the saved vertices are the ones the clicks picked');
  await page.screenshot({ path: join(artifacts, 'workbench-features.png') });

  // 4-5. Run and wait for ready.
  await byId('run').click();
  const t0 = Date.now();
  await page.waitForFunction(() => {
    const s = document.querySelector('[data-testid="status"]').textContent;
    return s === 'ready' || s.startsWith('error:');
  }, null, { timeout: 400000, polling: 250 });
  const status = await byId('status').textContent();
  checks.ok(status === 'ready', `status reads ready after the run (${((Date.now() - t0) / 1000).toFixed(1)} s)`, status);

  // 6. t = 0.5.
  await byId('t').fill('0.5');
  await page.waitForTimeout(300);
  checks.ok((await page.locator('#t-value').textContent()) === 't = 0.500', 'the slider sets t = 0.5');

  // 7. Screenshots; the player canvas is not blank: at least 1% of its pixels differ from the background,
  // in at least 20 shades (a shaded surface, not a flat fill).
  await byId('player').screenshot({ path: join(artifacts, 'player-t05.png') });
  await page.screenshot({ path: join(artifacts, 'workbench-mid-morph.png') });
  const drawn = async (id) => page.evaluate((id) => {
    const c = document.querySelector(`[data-testid="${id}"]`) || document.getElementById(id);
    const g = document.createElement('canvas');
    g.width = c.width;
    g.height = c.height;
    const ctx = g.getContext('2d');
    ctx.drawImage(c, 0, 0);
    const px = ctx.getImageData(0, 0, g.width, g.height).data;
    let differ = 0;
    const shades = new Set();
    for (let i = 0; i < px.length; i += 4)
      if (Math.abs(px[i] - 0x30) + Math.abs(px[i + 1] - 0x34) + Math.abs(px[i + 2] - 0x3c) > 40) {
        differ++;
        shades.add((px[i] >> 2) * 4096 + (px[i + 1] >> 2) * 64 + (px[i + 2] >> 2));
      }
    return [differ / (px.length / 4), shades.size];
  }, id);
  const [share, shades] = await drawn('player');
  checks.ok(share > 0.01 && shades >= 20, 'the player canvas shows the morph at t = 0.5',
            `${(100 * share).toFixed(1)}% of pixels drawn, ${shades} shades`);
  await byId('player').dblclick();  // frames the shape at this t
  await page.waitForTimeout(500);
  await byId('player').screenshot({ path: join(artifacts, 'player-t05-framed.png') });
  for (const id of ['source-view', 'target-view', 'stage-view']) {
    const [s, n] = await drawn(id);
    checks.ok(s > 0.01 && n >= 20, `the ${id} canvas is drawn`, `${(100 * s).toFixed(1)}%, ${n} shades`);
  }
  for (const stage of ['coarse', 'unwarped', 'morph']) {
    await page.selectOption('#stage', stage);
    await page.waitForTimeout(1500);
    await page.locator('#stage-view').screenshot({ path: join(artifacts, `stage-${stage}.png`) });
  }

  // The glb three.js plays: at weight 1 (t = 1) meta_target.obj, at t = 0 meta_source.obj, to float precision.
  const glbUrl = await byId('download-glb').getAttribute('href');
  const files = glbUrl.replace(/\/morph\.glb$/, '');
  const obj = async (name) => {
    const text = await (await fetch(server.url + files + '/' + name)).text();
    const v = [];
    for (const line of text.split('\n'))
      if (line.startsWith('v ')) v.push(...line.slice(2).trim().split(/\s+/).map(Number));
    return v;
  };
  for (const [t, name] of [[1, 'meta_target.obj'], [0, 'meta_source.obj']]) {
    await byId('t').fill(String(t));
    const { positions } = await page.evaluate(() => {
      const r = window.metamorph.morphedPositions();
      return { positions: Array.from(r.positions) };
    });
    const want = await obj(name);
    let worst = 0, scale = 0;
    for (let i = 0; i < want.length; i++) {
      worst = Math.max(worst, Math.abs(positions[i] - want[i]));
      scale = Math.max(scale, Math.abs(want[i]));
    }
    const ulp = scale * 2 ** -23;
    checks.ok(positions.length === want.length && worst <= 2 * ulp,
              `GLTFLoader's vertices at t = ${t} match ${name} to float precision`,
              `${positions.length / 3} vs ${want.length / 3} vertices, worst ${worst.toExponential(2)} (float ulp ${ulp.toExponential(2)})`);
  }
  const glbFile = join(artifacts, 'morph.glb');
  writeFileSync(glbFile, Buffer.from(await (await fetch(server.url + glbUrl)).arrayBuffer()));
  const v = await validateGlb(glbFile);
  console.log(v.line);
  checks.ok(v.errors === 0 && v.warnings === 0, 'glTF-Validator: 0 errors and 0 warnings on the played glb');
} catch (e) {
  checks.ok(false, 'the browser run finished', e.stack);
  if (page) await page.screenshot({ path: join(artifacts, 'failure.png') }).catch(() => {});
} finally {
  await browser.close();
  server.proc.kill('SIGTERM');
}
checks.ok(errors.length === 0, 'no console error', errors.join(' | '));
checks.finish();
