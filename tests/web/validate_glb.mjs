// The Khronos glTF-Validator (npm gltf-validator) on .glb files. As a program it prints one line per file
// given (errors, warnings, infos, and the first messages) and exits 1 if any file has an error or a
// warning: node tests/web/validate_glb.mjs FILE.glb...
import { readFile } from 'node:fs/promises';
import { pathToFileURL } from 'node:url';
import validator from 'gltf-validator';

// {errors, warnings, infos, line}: the counts and a printable summary.
export async function validateGlb(file) {
  const report = await validator.validateBytes(new Uint8Array(await readFile(file)), { uri: file, maxIssues: 20 });
  const { numErrors: errors, numWarnings: warnings, numInfos: infos, messages } = report.issues;
  const bad = errors + warnings > 0;
  let line = `${bad ? 'FAIL' : 'ok  '} ${file}: ${errors} errors, ${warnings} warnings, ${infos} infos`;
  for (const m of messages.filter((m) => m.severity <= (bad ? 1 : 2)).slice(0, 10))
    line += `\n     ${['error', 'warning', 'info', 'hint'][m.severity]} ${m.code} ${m.pointer ?? ''}: ${m.message}`;
  return { errors, warnings, infos, line };
}

if (import.meta.url === pathToFileURL(process.argv[1]).href) {
  let failed = false;
  for (const file of process.argv.slice(2)) {
    const r = await validateGlb(file);
    console.log(r.line);
    failed ||= r.errors + r.warnings > 0;
  }
  process.exit(failed ? 1 : 0);
}
