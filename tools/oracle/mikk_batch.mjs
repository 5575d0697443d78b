// Batch oracle for the live test: reads meshes from a binary file and writes the reference MikkTSpace
// tangents of each, so one node start serves hundreds of meshes.
//   node tools/oracle/mikk_batch.mjs IN.bin OUT.bin
// IN:  per mesh, little-endian: uint32 corner count n, then float32 positions[3n], normals[3n], uvs[2n]
//      (unindexed: three corners per triangle).
// OUT: per mesh, uint32 status (1 = ok, 0 = the oracle failed: the WebAssembly build traps on some inputs,
//      e.g. a mesh whose triangles are all degenerate), then float32 tangents[4n] (zeros when it failed).
import { readFileSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
const { generateTangents } = createRequire(import.meta.url)('mikktspace');

const [input, output] = process.argv.slice(2);
if (!input || !output) { console.error('usage: node mikk_batch.mjs IN.bin OUT.bin'); process.exit(2); }
const buf = readFileSync(input);
const view = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
const parts = [];
let at = 0;
const floats = (count) => {
  const a = new Float32Array(count);
  for (let i = 0; i < count; i++, at += 4) a[i] = view.getFloat32(at, true);
  return a;
};
while (at < buf.byteLength) {
  const n = view.getUint32(at, true); at += 4;
  const position = floats(3 * n), normal = floats(3 * n), texcoord = floats(2 * n);
  let tangents, ok = 1;
  try {
    tangents = generateTangents(position, normal, texcoord);
  } catch (e) {
    ok = 0;
    tangents = new Float32Array(4 * n);
  }
  const status = Buffer.alloc(4);
  status.writeUInt32LE(ok, 0);
  parts.push(status, Buffer.from(tangents.buffer, tangents.byteOffset, tangents.byteLength));
}
writeFileSync(output, Buffer.concat(parts));
