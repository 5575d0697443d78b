// Validates a glTF 2.0 file (.gltf or .glb) with the Khronos glTF validator (npm gltf-validator) and exits
// non-zero when it reports any error; prints the issue counts.
//   node tools/oracle/validate_gltf.mjs FILE
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
const validator = createRequire(import.meta.url)('gltf-validator');

const [file] = process.argv.slice(2);
if (!file) { console.error('usage: node validate_gltf.mjs FILE'); process.exit(2); }
const report = await validator.validateBytes(new Uint8Array(readFileSync(file)), {
  externalResourceFunction: () => Promise.reject(new Error('external resources are not used by tspace')),
});
const { numErrors, numWarnings, numInfos, messages } = report.issues;
for (const m of messages) if (m.severity === 0) console.error(`${file}: ${m.code} at ${m.pointer}: ${m.message}`);
console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos`);
process.exit(numErrors === 0 ? 0 : 1);
