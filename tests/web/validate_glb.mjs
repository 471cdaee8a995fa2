// Runs the Khronos glTF-Validator (npm gltf-validator) on each .glb given; prints one line per file
// (errors, warnings, infos, the first messages) and exits 1 if any file has an error or a warning.
// Usage: node tests/web/validate_glb.mjs FILE.glb...
import { readFile } from 'node:fs/promises';
import validator from 'gltf-validator';

let failed = false;
for (const file of process.argv.slice(2)) {
  const report = await validator.validateBytes(new Uint8Array(await readFile(file)), {
    uri: file,
    maxIssues: 20,
  });
  const { numErrors, numWarnings, numInfos, messages } = report.issues;
  const bad = numErrors + numWarnings > 0;
  failed ||= bad;
  console.log(`${bad ? 'FAIL' : 'ok  '} ${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos`);
  for (const m of messages.filter((m) => m.severity <= (bad ? 1 : 2)).slice(0, 10))
    console.log(`     ${['error', 'warning', 'info', 'hint'][m.severity]} ${m.code} ${m.pointer ?? ''}: ${m.message}`);
}
process.exit(failed ? 1 : 0);
