#!/usr/bin/env python3
"""What --deep (model.md §9) costs: the same frame rendered flat and flat + deep, round
after round in turn, each a whole process (wall time, peak RSS of that child), with the
deep file's size and samples per pixel from the -v line.
    python3 bench/deep.py [--build build] [--res 1280x720] [--rounds 3]      # the sample
    python3 bench/deep.py --vdb bench/out/sphere-1000.vdb --res 1920x1080 --rounds 1 \\
        --flags "--sigma-s 0.9 --sigma-a 0.1 --half"                     # the 995^3 sphere
(bench/sphere.py --generate-only makes the sphere.)
"""
import argparse, os, re, shlex, statistics, subprocess, tempfile, time

ap = argparse.ArgumentParser()
ap.add_argument("--build", default=os.environ.get("VDBMARCH_BUILD", "build"))
ap.add_argument("--vdb", default="", help="a .vdb (default: the sample, generated)")
ap.add_argument("--res", default="1280x720")
ap.add_argument("--rounds", type=int, default=3)
ap.add_argument("--flags", default="", help="more render flags, one shell-quoted string")
ap.add_argument("--deep-opacity", default="0.02")
a = ap.parse_args()
out = tempfile.mkdtemp(dir=os.environ.get("TMPDIR"))
vdb = a.vdb
if not vdb:
    vdb = os.path.join(out, "sample.vdb")
    subprocess.run([os.path.join(a.build, "vdbmarch_make_sample"), vdb], check=True, capture_output=True)
base = [os.path.join(a.build, "vdbmarch"), "render", vdb, "--res", a.res, "-v", "-o", os.path.join(out, "flat.exr")]
base += shlex.split(a.flags)
deep = os.path.join(out, "deep.exr")
variants = {"flat": [], "flat + deep": ["--deep", deep, "--deep-opacity", a.deep_opacity]}


def run(cmd):
    start = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    err = p.stderr.read()
    _, status, usage = os.wait4(p.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"failed: {' '.join(cmd)}\n{err}")
    return time.perf_counter() - start, usage.ru_maxrss * 1024, err


results = {k: [] for k in variants}
for r in range(a.rounds):
    for name, extra in variants.items():
        results[name].append(run(base + extra))
print(f"{os.path.basename(vdb)} at {a.res} {a.flags}, {a.rounds} rounds ({os.cpu_count()} cores)")
flat = statistics.median(t for t, _, _ in results["flat"])
for name, rs in results.items():
    t = statistics.median(x for x, _, _ in rs)
    rss = max(m for _, m, _ in rs)
    line = f"  {name:<12} median {t:7.2f} s  min {min(x for x, _, _ in rs):7.2f} s  ratio {t / flat:5.3f}  peak RSS {rss / 2**20:7.0f} MiB"
    m = re.search(r"deep: (\d+) samples, ([0-9.]+) a pixel .*?, ([0-9.]+ MiB)", rs[-1][2])
    if m:
        line += f"  deep file {m.group(3)}, {int(m.group(1)):,} samples, {m.group(2)} a pixel"
    print(line)
