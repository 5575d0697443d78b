// The JavaScript peers of the accuracy-vs-time benchmark, run on the meshes bench/accuracy_vs_time.cpp
// dumped (--dump DIR): the reference MikkTSpace (npm mikktspace, WebAssembly), meshoptimizer's tangent
// generator (npm meshoptimizer, MeshoptTangents, WebAssembly; default and Compatible modes) and three.js
// BufferGeometry.computeTangents (npm three, plain JavaScript). For each mesh and peer it writes
// DIR/meshI.PEER.bin (per-corner vec4, float32) and DIR/meshI.PEER.txt ("ns_per_tri runtime").
// Time: the median of REPS calls of the tangent generation alone (inputs prepared outside).
//   node tools/oracle/peers.mjs DIR [REPS]
import { readFileSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
const require = createRequire(import.meta.url);
const { generateTangents } = require('mikktspace');
const { MeshoptTangents } = await import('meshoptimizer/tangents');
const THREE = await import('three');

const [dir, repsArg] = process.argv.slice(2);
const reps = Number(repsArg || 3);
await MeshoptTangents.ready;
const node = `node ${process.versions.node}`;

function median(f) {
  const times = [];
  let result;
  for (let r = 0; r < reps; r++) {
    const t0 = process.hrtime.bigint();
    result = f();
    times.push(Number(process.hrtime.bigint() - t0));
  }
  times.sort((a, b) => a - b);
  return [times[Math.floor(times.length / 2)], result];
}

for (const line of readFileSync(`${dir}/meshes.txt`, 'utf8').trim().split('\n')) {
  const [id, name, trisText] = line.split('\t');
  const tris = Number(trisText);
  const buf = readFileSync(`${dir}/${id}.bin`);
  const view = new DataView(buf.buffer, buf.byteOffset, buf.byteLength);
  let at = 0;
  const u32 = () => { const v = view.getUint32(at, true); at += 4; return v; };
  const f32s = (n) => { const a = new Float32Array(n); for (let i = 0; i < n; i++, at += 4) a[i] = view.getFloat32(at, true); return a; };
  const nv = u32();
  const pos = f32s(3 * nv), nrm = f32s(3 * nv), uv = f32s(2 * nv);
  const ni = u32();
  const idx = new Uint32Array(ni);
  for (let i = 0; i < ni; i++, at += 4) idx[i] = view.getUint32(at, true);
  // Per-corner (unindexed) copies: what the reference and meshoptimizer's unindexed path take.
  const cp = new Float32Array(3 * ni), cn = new Float32Array(3 * ni), cu = new Float32Array(2 * ni);
  for (let c = 0; c < ni; c++) {
    const v = idx[c];
    cp.set(pos.subarray(3 * v, 3 * v + 3), 3 * c);
    cn.set(nrm.subarray(3 * v, 3 * v + 3), 3 * c);
    cu.set(uv.subarray(2 * v, 2 * v + 2), 2 * c);
  }
  const save = (peer, ns, runtime, corners) => {
    writeFileSync(`${dir}/${id}.${peer}.bin`, Buffer.from(corners.buffer, corners.byteOffset, corners.byteLength));
    writeFileSync(`${dir}/${id}.${peer}.txt`, `${ns / tris} ${runtime}\n`);
  };
  {
    const [ns, t] = median(() => generateTangents(cp, cn, cu));
    save('mikktspace-wasm', ns, `${node}, WebAssembly`, t);
  }
  for (const [peer, flags] of [['meshopt', []], ['meshopt-compatible', ['Compatible']]]) {
    const [ns, t] = median(() => MeshoptTangents.generateTangents(null, cp, 3, cn, 3, cu, 2, flags));
    save(peer, ns, `${node}, WebAssembly`, t);
  }
  {
    // three.js works on an indexed BufferGeometry and writes a per-vertex 'tangent' attribute.
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setAttribute('normal', new THREE.BufferAttribute(nrm, 3));
    g.setAttribute('uv', new THREE.BufferAttribute(uv, 2));
    g.setIndex(new THREE.BufferAttribute(idx, 1));
    const [ns, geometry] = median(() => { g.computeTangents(); return g; });
    const tv = geometry.getAttribute('tangent').array;
    const t = new Float32Array(4 * ni);
    for (let c = 0; c < ni; c++) t.set(tv.subarray(4 * idx[c], 4 * idx[c] + 4), 4 * c);
    save('three', ns, `${node}, JavaScript`, t);
  }
  console.log(`${name}: peers done`);
}
