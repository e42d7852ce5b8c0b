#!/usr/bin/env python3
"""Speed benchmark: vdbmarch against OpenVDB's vdb_render at matched work, side by side.

Run from the repository root after building (scripts/setup.sh):
    python3 bench/compare.py [--quick] [--out bench/results.md]
Each case renders the same camera, resolution, step sizes and light with both programs
(vdbmarch with `--shadow-estimator lattice --shadow-step 1`, vdb_render's shadow march);
vdb_render gets -gain 0 -cutoff 3e-8 (T < 1e-4 like our default early termination) and
its per-voxel coefficients converted from ours (sigma x density scale x voxel size).
Wall times are best-of-N whole-process runs (load + render + write), one after another.
With --baseline BUILD_DIR every vdbmarch command also runs with that build's binary, right
after the new one: an A/B of a change, in the same table.
"""
import argparse, json, os, re, subprocess, sys, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.environ.get("VDBMARCH_BUILD", os.path.join(ROOT, "build"))
VDBMARCH = os.path.join(BUILD, "vdbmarch")
MAKE_SAMPLE = os.path.join(BUILD, "vdbmarch_make_sample")
OUT = os.path.join(ROOT, "bench", "out")
SHARED = os.path.join(ROOT, "..", "shared", "data", "vdb")


def run(cmd):
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    dt = time.perf_counter() - t
    if p.returncode != 0:
        sys.exit(f"failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr}")
    return dt, p.stderr


def best(cmd, repeat):
    runs = [run(cmd) for _ in range(repeat)]
    return min(r[0] for r in runs), runs[-1][1]


def samples_per_second(log):
    m = re.search(r"in ([0-9.]+) s: .* rays/s, ([0-9.e+]+) samples/s", log)
    return float(m.group(2)) if m else float("nan")


def traversal(log):
    m = re.search(r"traversal: (\w+)", log)
    return m.group(1) if m else "?"


# Matched work: vdb_render marches its shadow rays at -shadowstep 1 voxel, so vdbmarch uses
# the `lattice` estimator at shadow step 1 unless a case asks for another (`extra`).
MATCHED = ("--shadow-estimator", "lattice", "--shadow-step", "1")
VDB_RENDER = {}
BASELINE = None  # --baseline: another build's vdbmarch, run beside every vdbmarch command


def case(name, vdb, eye, lookat, res, sigma_s, voxel, threads, traversals, repeat, extra=MATCHED):
    rows = []
    common = ["--eye", ",".join(map(str, eye)), "--lookat", ",".join(map(str, lookat)),
              "--fov", "40", "--res", res, "--sigma-s", str(sigma_s), "--step", "0.5",
              "--light", "0.3,0.8,0.52,3", "-v"] + list(extra)
    for t in threads:
        vr = ["vdb_render", vdb, os.path.join(OUT, f"{name}-vdb_render.exr"), "-res", res,
              "-translate", ",".join(map(str, eye)), "-lookat", ",".join(map(str, lookat)),
              "-up", "0,1,0", "-fov", "40", "-step", "0.5", "-shadowstep", "1", "-gain", "0",
              "-cutoff", "3e-8", "-light", "0.3,0.8,0.52,3,3,3", "-absorb", "0,0,0",
              "-scatter", ",".join([str(sigma_s * voxel)] * 3), "-cpus", str(t)]
        key = (name, res, t)  # one vdb_render run serves every vdbmarch variant of a case
        if key not in VDB_RENDER:
            VDB_RENDER[key] = best(vr, repeat)[0]
        ref = VDB_RENDER[key]
        for trav in traversals:
            cmd = [VDBMARCH, "render", vdb, "-o", os.path.join(OUT, f"{name}-{trav}-{t}.exr"),
                   "--threads", str(t), "--traversal", trav] + common
            wall, log = best(cmd, repeat)
            base = float("nan")
            if BASELINE:
                out = os.path.join(OUT, f"{name}-{trav}-{t}-baseline.exr")
                base = best([BASELINE, "render", vdb, "-o", out] + cmd[5:], repeat)[0]
            label = trav + "".join(" " + e for e in extra if extra != MATCHED)
            rows.append((name, res, t, label, traversal(log), wall, samples_per_second(log), ref, base))
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="640x360, one run each (smoke test of the script)")
    ap.add_argument("--repeat", type=int, default=1, help="runs per command; the best is kept")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results.md"))
    ap.add_argument("--cases", default="sample,dense128,smoke1,scatter,lightcache,estimators",
                    help="comma-separated subset of: %(default)s")
    ap.add_argument("--baseline", help="a build folder whose vdbmarch runs beside each command (A/B column)")
    a = ap.parse_args()
    global BASELINE
    if a.baseline:
        BASELINE = os.path.join(a.baseline, "vdbmarch")
    cases = set(a.cases.split(","))
    os.makedirs(OUT, exist_ok=True)
    sample = os.path.join(ROOT, "data", "sample_cloud.vdb")
    dense = os.path.join(OUT, "dense128.vdb")
    subprocess.run([MAKE_SAMPLE, sample], check=True, capture_output=True)
    subprocess.run([MAKE_SAMPLE, dense, "--dense", "128"], check=True, capture_output=True)
    scatter = os.path.join(OUT, "scatter60.vdb")
    subprocess.run([MAKE_SAMPLE, scatter, "--scatter", "60"], check=True, capture_output=True)
    res = "640x360" if a.quick else "1280x720"
    rows = []
    # The sample cloud (sparse: 37 % of its box active, empty space around it).
    if "sample" in cases:
        rows += case("sample", sample, (0, 0.2, 12), (0, 0.2, 0), res, 1.0, 0.05, [1, 2],
                     ["auto", "hdda", "dda"], a.repeat)
    # A fully dense 128^3 float block: the dense DDA's home ground.
    # vdb_render needs minutes for exact shadows through a dense block: half the pixels.
    small = "640x360" if not a.quick else "320x180"
    if "dense128" in cases:
        rows += case("dense128", dense, (0, 0, 2.6), (0, 0, 0), small, 8.0, 1 / 128, [2],
                     ["auto", "hdda", "dda"], a.repeat)
    smoke = os.path.join(SHARED, "openvdb_sample_smoke1_houdini_lib1.1.vdb")
    if "smoke1" in cases and os.path.exists(smoke):
        rows += case("smoke1", smoke, (-7.4, 40.5, 260), (-7.4, 40.5, 0.5), small, 2.0, 0.47619, [2],
                     ["auto", "hdda", "dda"], a.repeat)
    # Very sparse: 60 puffs in a 16-unit cube, 0.2 % of the box active (auto picks HDDA).
    if "scatter" in cases:
        rows += case("scatter60", scatter, (0, 0, 24), (0, 0, 0), res, 8.0, 0.05, [2], ["auto", "hdda", "dda"],
                     a.repeat)
    # vdbmarch's defaults (exact shadows, `--light-cache auto`) against vdb_render's matched run.
    if "lightcache" in cases:
        for name, vdb, eye, look, r, sig, vox in (("sample", sample, (0, 0.2, 12), (0, 0.2, 0), res, 1.0, 0.05),
                                                  ("smoke1", smoke, (-7.4, 40.5, 260), (-7.4, 40.5, 0.5), small,
                                                   2.0, 0.47619)):
            if os.path.exists(vdb):
                rows += case(name, vdb, eye, look, r, sig, vox, [2], ["auto"], a.repeat, extra=("--light-cache", "auto"))
    # The cost of the default `exact` shadow estimator against `lattice` at shadow steps
    # 1 and 0.5 (0.5 is what `lattice` needs to come within 0.1 % of exact: shadow_bias.py).
    if "estimators" in cases:
        for est in (("--shadow-estimator", "exact"), ("--shadow-estimator", "lattice", "--shadow-step", "0.5"), MATCHED):
            for trav in ("dda", "hdda"):
                rows += case("sample", sample, (0, 0.2, 12), (0, 0.2, 0), res, 1.0, 0.05, [2], [trav], a.repeat,
                             extra=est)

    ab = " baseline s | new / baseline |" if BASELINE else ""
    lines = ["| volume | res | threads | --traversal | chosen | vdbmarch s | samples/s | vdb_render s | speed-up |" + ab,
             "|---|---|---|---|---|---|---|---|---|" + ("---|---|" if BASELINE else "")]
    for (name, r, t, trav, chosen, wall, sps, ref, base) in rows:
        line = f"| {name} | {r} | {t} | {trav} | {chosen} | {wall:.2f} | {sps:.3g} | {ref:.2f} | {ref / wall:.2f}x |"
        if BASELINE:
            line += f" {base:.2f} | {wall / base:.3f} |"
        lines.append(line)
    cpu = subprocess.run(["sh", "-c", "grep -m1 'model name' /proc/cpuinfo | cut -d: -f2"],
                         capture_output=True, text=True).stdout.strip()
    text = (f"Measured {time.strftime('%Y-%m-%d')} on {cpu} ({os.cpu_count()} cores) by "
            f"`python3 bench/compare.py{' --quick' if a.quick else ''}"
            f"{' --cases ' + a.cases if a.cases != ap.get_default('cases') else ''}"
            f"{' --baseline ' + a.baseline if a.baseline else ''}`\n\n" + "\n".join(lines) + "\n")
    print(text)
    with open(a.out, "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
