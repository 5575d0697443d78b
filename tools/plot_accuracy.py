#!/usr/bin/env python3
"""Turns the accuracy-vs-time results (bench/accuracy_vs_time.cpp, TSV) into docs/accuracy-vs-time.md and
docs/accuracy-vs-time.svg (gnuplot). Standard library only.
  tools/plot_accuracy.py RESULTS.tsv DOCS_DIR "COMMAND THAT PRODUCED IT"
"""
import csv, os, platform, subprocess, sys

results, docs, command = sys.argv[1], sys.argv[2], sys.argv[3].strip()
rows = list(csv.DictReader(open(results), delimiter='\t'))
for r in rows:
    for k in ('ns_per_tri', 'x_memcpy', 'scratch_B_per_tri', 'mean_deg', 'p99_deg', 'max_deg', 'mikk_max_abs'):
        r[k] = float(r[k])
    r['triangles'] = int(r['triangles'])
    r['sign_mismatches'] = int(r['sign_mismatches'])

def cpu():
    try:
        for line in open('/proc/cpuinfo'):
            if line.startswith('model name'):
                return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or 'unknown'

def fmt(x, digits=3):
    if x < 0:
        return '—'
    if x == 0:
        return '0'
    return f'{x:.{digits}g}'

meshes = []
for r in rows:
    if r['mesh'] not in meshes:
        meshes.append(r['mesh'])

# The plot: mean error against the analytic tangent on the largest jittered torus, against ns/triangle.
target = [m for m in meshes if m.startswith('jittered torus')][-1]
points = [r for r in rows if r['mesh'] == target and r['mean_deg'] > 0 and r['ns_per_tri'] > 0]
dat = os.path.join(docs, 'accuracy-vs-time.dat')
with open(dat, 'w') as f:
    for r in points:
        series = 0 if r['method'].startswith('tspace') else 1
        f.write(f'{r["ns_per_tri"]} {r["mean_deg"]} "{r["method"]}" {series}\n')
svg = os.path.join(docs, 'accuracy-vs-time.svg')
gp = f'''set terminal svg size 980,640 dynamic enhanced font "sans,12" background "white"
set output "{svg}"
set title "{target}: mean angular error against the analytic tangent vs time (one thread)"
set logscale xy
set xlabel "ns per triangle (log)"
set ylabel "mean error, degrees (log)"
set grid
set key top right
plot "{dat}" using ($4==0?$1:1/0):2 with points pt 7 ps 1.2 lc rgb "#1f77b4" title "tspace", \\
     "{dat}" using ($4==1?$1:1/0):2 with points pt 5 ps 1.2 lc rgb "#d62728" title "peers", \\
     "{dat}" using 1:2:3 with labels offset 0.6,0.6 left font ",9" notitle
'''
subprocess.run(['gnuplot'], input=gp, text=True, check=True)
os.remove(dat)

out = []
out.append('# What accuracy costs in time\n')
out.append('![error vs time](accuracy-vs-time.svg)\n')
out.append(f'Produced by `{command}` on {platform.machine()}, {os.cpu_count()} cores ({cpu()}), one thread; tspace and '
           'Assimp in one C++ process (Google Benchmark, median of repetitions), the npm peers in node (median of '
           'repetitions of the call alone). `x memcpy` divides by a memcpy measured in the same run of the bytes a '
           'per-vertex method reads and writes (positions, normals, UVs and indices in, a vec4 per vertex and the '
           'indices out), the same divisor for every row so that the column compares the rows; methods that write '
           'a frame per corner move more (tspace_bench pairs mikktspace with its own 76 MB, docs/benchmarks.md). Error: angle to the analytic tangent (parametric surfaces; the poles of the '
           'sphere have none). MikkTSpace agreement: the largest per-component difference from the reference '
           '(tspace\'s mikktspace mode, bit-identical to it) and the corners whose sign differs. '
           'The machine is shared; single figures vary by ±30 %, ratios less.\n')
out.append('## Which method for which need\n')
out.append(f'On {target}:\n')
out.append('| method | runtime | ns/tri | x memcpy | mean° | p99° | max° | vs MikkTSpace max |Δ| | sign mismatches |')
out.append('|---|---|---|---|---|---|---|---|---|')
for r in sorted([r for r in rows if r['mesh'] == target and not r['method'].startswith('memcpy')], key=lambda r: r['ns_per_tri']):
    out.append(f'| {r["method"]} | {r["runtime"]} | {fmt(r["ns_per_tri"])} | {fmt(r["x_memcpy"])} | {fmt(r["mean_deg"])} | '
               f'{fmt(r["p99_deg"])} | {fmt(r["max_deg"])} | {fmt(r["mikk_max_abs"])} | {r["sign_mismatches"]} |')
out.append('')
def on_target(method):
    return next((r for r in rows if r['mesh'] == target and r['method'] == method), None)
mikk, wasm = on_target('tspace mikktspace'), on_target('npm mikktspace-wasm')
speedup = f', {wasm["ns_per_tri"] / mikk["ns_per_tri"]:.0f}x faster than its WebAssembly build here' if mikk and wasm else ''
out.append('- Baking for a renderer that uses MikkTSpace: `mikktspace` (identical to the reference'
           f'{speedup}; the C code\'s own speed is in docs/benchmarks.md).')
fast_rows = [r for r in (on_target('tspace fast (area)'), on_target('tspace fast (none)')) if r]
fast_lo, fast_hi = (f'{min(r["ns_per_tri"] for r in fast_rows):.0f}', f'{max(r["ns_per_tri"] for r in fast_rows):.0f}') if fast_rows else ('', '')
fast_ns = f', {fast_lo if fast_lo == fast_hi else fast_lo + "-" + fast_hi} ns/triangle here' if fast_rows else ''
out.append(f'- Runtime import where speed matters: `fast (area)` or `fast (none)`{fast_ns}.')
out.append('- The most accurate frames: `quality (angle)`, lowest mean error everywhere; on the regular sphere '
           'and torus it also removes the seam error MikkTSpace keeps (max 0.0005 vs 0.18 degrees at 1M). On '
           'the jittered torus every method\'s maximum comes from a few slivers whose UVs are nearly collinear.')
out.append('- Sign mismatches against MikkTSpace on the jittered torus are its folded triangles, where both the UV '
           'and the geometric orientation flip: tspace\'s w = sign(N . (T x B)) stays +1 (the bitangent still '
           'matches the UVs), MikkTSpace\'s sign follows the UV area alone.\n')
out.append('## Every mesh, every method\n')
for mesh in meshes:
    mrows = [r for r in rows if r['mesh'] == mesh]
    out.append(f'### {mesh} ({mrows[0]["triangles"]} triangles)\n')
    out.append('| method | runtime | ns/tri | x memcpy | scratch B/tri | mean° | p99° | max° | vs MikkTSpace max |Δ| | sign mismatches |')
    out.append('|---|---|---|---|---|---|---|---|---|---|')
    for r in mrows:
        out.append(f'| {r["method"]} | {r["runtime"]} | {fmt(r["ns_per_tri"])} | {fmt(r["x_memcpy"])} | {fmt(r["scratch_B_per_tri"])} | '
                   f'{fmt(r["mean_deg"])} | {fmt(r["p99_deg"])} | {fmt(r["max_deg"])} | {fmt(r["mikk_max_abs"])} | {r["sign_mismatches"]} |')
    out.append('')
out.append('## Normal-map encodings: error vs bits vs throughput\n')
enc_path = os.path.join(docs, 'accuracy-vs-time-encodings.json')
if os.path.exists(enc_path):
    import json
    bits = {'unorm8': 24, 'snorm8': 24, 'unorm16': 48, 'rg8': 16, 'rg16': 32, 'oct8': 16, 'oct8_best': 16, 'oct16': 32, 'oct16_best': 32}
    table = {}
    for b in json.load(open(enc_path))['benchmarks']:
        fmt_name, op = b['name'].replace('BM_', '').split('/')[:2]
        t = table.setdefault(fmt_name, {})
        t[op] = b['texels_per_s'] / 1e6
        t['mean'], t['max'] = b['mean_deg'], b['max_deg']
    out.append('1,048,576 uniform hemisphere normals, one thread (bench/bench_encode.cpp); details in [encodings.md](encodings.md).\n')
    out.append('| format | bits / texel | mean error° | max error° | encode M texels/s | decode M texels/s |')
    out.append('|---|---|---|---|---|---|')
    for name, t in table.items():
        out.append(f'| {name} | {bits.get(name, "?")} | {fmt(t["mean"])} | {fmt(t["max"])} | {fmt(t.get("encode", -1))} | {fmt(t.get("decode", -1))} |')
    out.append('')
open(os.path.join(docs, 'accuracy-vs-time.md'), 'w').write('\n'.join(out) + '\n')
print(os.path.join(docs, 'accuracy-vs-time.md'), svg)
