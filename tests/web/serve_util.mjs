// Shared by the workbench tests: start `metamorph serve` on a free port and stop it; a temporary folder.
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';

export const cli = process.env.MM_CLI || 'build/metamorph';

export function tempDir(prefix) {
  const dir = mkdtempSync(join(tmpdir(), prefix));
  process.on('exit', () => rmSync(dir, { recursive: true, force: true }));
  return dir;
}

// Starts the server; resolves to {url, proc, exited()} once it prints its address.
export function startServer(args) {
  const proc = spawn(cli, ['serve', '--port', '0', ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
  let exitCode = null;
  proc.on('exit', (code, signal) => (exitCode = code ?? signal));
  proc.stderr.on('data', (d) => process.stderr.write(`[serve] ${d}`));
  return new Promise((resolve, reject) => {
    let out = '';
    proc.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/([0-9.]+):(\d+)\//);
      if (m) resolve({ url: `http://${m[1]}:${m[2]}`, proc, exited: () => exitCode });
    });
    proc.on('exit', (code) => reject(new Error(`metamorph serve exited (${code}) before listening: ${out}`)));
    setTimeout(() => reject(new Error('metamorph serve did not start in 30 s')), 30000);
  });
}

// Tallies checks; prints "N passed, M failed" at the end and sets the exit code.
export class Checks {
  constructor() {
    this.passed = 0;
    this.failed = 0;
  }
  ok(cond, what, detail = '') {
    if (cond) {
      this.passed++;
      console.log(`ok   ${what}`);
    } else {
      this.failed++;
      console.log(`FAIL ${what}${detail ? `: ${detail}` : ''}`);
    }
    return cond;
  }
  finish() {
    console.log(`${this.passed} passed, ${this.failed} failed`);
    process.exitCode = this.failed ? 1 : 0;
  }
}
