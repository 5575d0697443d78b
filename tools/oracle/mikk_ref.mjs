// Reference MikkTSpace tangents for a triangulated OBJ, from the npm package `mikktspace` 1.1.1 (a WebAssembly
// build bit-identical to the original C code). Writes one line per triangle corner, "x y z w", 9 significant
// digits, triangles in OBJ face order: the same layout as `tspace tangents`.
//   node tools/oracle/mikk_ref.mjs IN.obj OUT.txt
// Every face must be a triangle with v/vt/vn on every corner (the fixtures are written that way).
import { readFileSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
const { generateTangents } = createRequire(import.meta.url)('mikktspace');

export function readObjCorners(path) {
  const v = [], vt = [], vn = [];
  const pos = [], nrm = [], uv = [];
  const lines = readFileSync(path, 'utf8').split('\n');
  lines.forEach((raw, lineNo) => {
    const f = raw.trim().split(/\s+/);
    if (f[0] === 'v') v.push(f.slice(1, 4).map(Number));
    else if (f[0] === 'vt') vt.push(f.slice(1, 3).map(Number));
    else if (f[0] === 'vn') vn.push(f.slice(1, 4).map(Number));
    else if (f[0] === 'f') {
      if (f.length !== 4) throw new Error(`${path}:${lineNo + 1}: only triangles are supported`);
      for (const c of f.slice(1)) {
        const [a, b, n] = c.split('/').map(Number);
        if (!(a && b && n)) throw new Error(`${path}:${lineNo + 1}: every corner needs v/vt/vn`);
        const at = (arr, i) => arr[i < 0 ? arr.length + i : i - 1];
        pos.push(...at(v, a)); uv.push(...at(vt, b)); nrm.push(...at(vn, n));
      }
    }
  });
  return { position: new Float32Array(pos), normal: new Float32Array(nrm), texcoord: new Float32Array(uv) };
}

export function formatTangents(t) {
  const out = [];
  for (let i = 0; i < t.length; i += 4) {
    out.push([t[i], t[i + 1], t[i + 2], t[i + 3]].map((x) => Number(x.toPrecision(9)).toString()).join(' '));
  }
  return out.join('\n') + '\n';
}

if (import.meta.url === `file://${process.argv[1]}`) {
  const [input, output] = process.argv.slice(2);
  if (!input || !output) { console.error('usage: node mikk_ref.mjs IN.obj OUT.txt'); process.exit(2); }
  const m = readObjCorners(input);
  writeFileSync(output, formatTangents(generateTangents(m.position, m.normal, m.texcoord)));
}
