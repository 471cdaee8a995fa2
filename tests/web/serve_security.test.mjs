// `metamorph serve` refuses what it must, each time with a JSON error, and keeps serving: paths out of
// --root ('..', absolute, a symlink), an upload over --max-upload-mb, malformed and invalid models, bad
// file names and requests, a second morph past --jobs. After every refusal the server still answers.
import { mkdirSync, symlinkSync, writeFileSync, copyFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { Checks, startServer, tempDir } from './serve_util.mjs';

const checks = new Checks();
const tmp = tempDir('mm-serve-security-');
const root = join(tmp, 'root'), outside = join(tmp, 'outside');
mkdirSync(join(root, 'sub'), { recursive: true });
mkdirSync(outside);
copyFileSync(resolve('tests/data/models/spot.obj'), join(root, 'spot.obj'));
copyFileSync(resolve('tests/data/models/spot.obj'), join(outside, 'secret.obj'));
symlinkSync(outside, join(root, 'link-out'));
symlinkSync(join(outside, 'secret.obj'), join(root, 'sub', 'secret-link.obj'));

const server = await startServer(['--root', root, '--max-upload-mb', '1', '--jobs', '1']);
const url = server.url;

async function call(method, path, body, type = 'application/json') {
  try {
    const res = await fetch(url + path, { method, body, headers: body ? { 'Content-Type': type } : {} });
    const text = await res.text();
    let json = null;
    try {
      json = JSON.parse(text);
    } catch {}
    return { status: res.status, json, text };
  } catch (e) {
    return { status: 0, json: null, text: String(e.cause?.code || e.message) };
  }
}

async function stillServing(after) {
  const r = await call('GET', '/api/info');
  checks.ok(r.status === 200 && server.exited() === null, `still serving after ${after}`);
}

// A refusal: a 4xx status with {"error": ...} mentioning `words`.
async function refused(what, r, words) {
  const msg = r.json?.error ?? '';
  checks.ok(r.status >= 400 && r.status < 500 && typeof msg === 'string' && words.test(msg),
            `${what} is refused with a JSON error`, `${r.status} ${r.text.slice(0, 200)}`);
  await stillServing(what);
}

const open = (path) => call('POST', '/api/models/open', JSON.stringify({ path }));
await refused("a '..' path", await open('../outside/secret.obj'), /'\.\.' is refused/);
await refused("a '..' inside a path", await open('sub/../../outside/secret.obj'), /'\.\.' is refused/);
await refused('an absolute path', await open(join(outside, 'secret.obj')), /absolute/);
await refused('/etc/passwd', await open('/etc/passwd'), /absolute/);
await refused('a symlinked folder out of the root', await open('link-out/secret.obj'), /outside --root/);
await refused('a symlinked file out of the root', await open('sub/secret-link.obj'), /outside --root/);
await refused('a listing through a symlink', await call('GET', '/api/files?dir=link-out'), /outside --root/);
await refused("a '..' listing", await call('GET', '/api/files?dir=..'), /'\.\.' is refused/);
const listing = await call('GET', '/api/files');
checks.ok(listing.status === 200 && !listing.text.includes('link-out') && listing.text.includes('spot.obj'),
          'the listing shows spot.obj and hides the symlink out of the root', listing.text);
const good = await open('spot.obj');
checks.ok(good.status === 200 && good.json.vertices === 2930, 'a model under the root opens', good.text);

// Uploads.
const big = new Uint8Array(2 << 20).fill(0x20);
const over = await call('POST', '/api/models?name=big.obj', big, 'application/octet-stream');
checks.ok(over.status === 413 && /larger than the limit/.test(over.json?.error ?? '') || over.status === 0,
          'an upload over --max-upload-mb gets 413', `${over.status} ${over.text.slice(0, 200)}`);
checks.ok(over.status === 413, 'the 413 answer reaches the client (JSON)', `${over.status} ${over.text.slice(0, 120)}`);
await stillServing('an oversized upload');
const upload = (name, text) => call('POST', `/api/models?name=${encodeURIComponent(name)}`, text, 'application/octet-stream');
await refused('a malformed OBJ', await upload('broken.obj', 'v 1 2\nv 0 0 0\nf 1 2 9\n'), /broken\.obj/);
await refused('a truncated binary PLY',
              await upload('cut.ply', 'ply\nformat binary_little_endian 1.0\nelement vertex 10\nproperty float x\n' +
                                        'property float y\nproperty float z\nelement face 4\n' +
                                        'property list uchar int vertex_indices\nend_header\n\x01\x02'), /cut\.ply/);
await refused('an open mesh (the CLI\'s own check)',
              await upload('open.obj', 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 2 3 4\n'), /boundary|open/);
await refused('a name without a mesh extension', await upload('notes.txt', 'hello'), /must end in/);
await refused('a name that climbs', await upload('../../etc/x.sh', 'x'), /must end in/);
const climbing = await upload('../../../tmp/evil.obj', 'v 0 0 0\n');
checks.ok(climbing.status >= 400 && !/\.\.\//.test(climbing.json?.error ?? '..'),
          'an upload name with ../ is reduced to its base name', climbing.text);
await stillServing('a climbing upload name');

// Requests.
await refused('a non-JSON run request', await call('POST', '/api/jobs', 'not json'), /not JSON/);
await refused('a run of unknown models', await call('POST', '/api/jobs', JSON.stringify({ source: 'x', target: 'y' })), /unknown model/);
await refused('an unknown job', await call('GET', '/api/jobs/abc123'), /unknown job/);
await refused('an unknown route', await call('GET', '/api/nothing'), /no such resource/);
await refused('a bad option', await call('POST', '/api/jobs', JSON.stringify({ source: good.json.id, target: good.json.id, frames: -3 })), /frames/);

// The job limit: a second morph while one runs gets 429; cancelling the first frees the slot.
const run = () => call('POST', '/api/jobs', JSON.stringify({ source: good.json.id, target: good.json.id, frames: 2 }));
const first = await run();
const second = await run();
checks.ok(first.status === 202, 'a morph starts', first.text);
checks.ok(second.status === 429 && /limit is 1/.test(second.json?.error ?? ''), 'a second morph past --jobs 1 gets 429', second.text);
await call('POST', `/api/jobs/${first.json.id}/cancel`);
let st;
for (let i = 0; i < 600; i++) {
  st = (await call('GET', `/api/jobs/${first.json.id}`)).json;
  if (st.state !== 'running') break;
  await new Promise((r) => setTimeout(r, 100));
}
checks.ok(st.state === 'cancelled' || st.state === 'done', `the cancelled morph ends (${st.state})`);
await stillServing('a cancelled morph');

server.proc.kill('SIGTERM');
// Open keep-alive connections hold it for up to their 5 s timeout.
for (let i = 0; i < 100 && server.exited() === null; i++) await new Promise((r) => setTimeout(r, 100));
checks.ok(server.exited() === 0, 'the server exits cleanly on SIGTERM', String(server.exited()));
checks.finish();
