#!/usr/bin/env python3
"""Light-cache error: every medium rendered with `--light-cache on` against exact shadow
rays (`--light-cache off`), same camera, seed and camera step, so the only difference is
the cache. Reports relative RMSE (RMS of the RGB difference over the RMS of the exact
image), the image-mean difference, the cache's levels and both render times.

Run from the repository root after building:
    python3 bench/light_cache_error.py [--res 320x180] [--spp 1] [--out bench/light_cache_error.md]
Bounds (issue 6): relative RMSE <= 0.3 %, |mean| <= 0.1 % on every case.
"""
import argparse, math, os, re, subprocess, sys, time

from compare import MAKE_SAMPLE, OUT, SHARED, VDBMARCH, ROOT

# (label, file, extra flags). Every file of ../shared/data/vdb that renders, the sample,
# and the 995^3 fog sphere of bench/sphere.py (when generated).
CASES = [
    ("Blender smoke `density`", os.path.join(SHARED, "blender_mantaflow_smoke_lib8_24grids_0001.vdb"), []),
    ("Houdini 15 fog sphere", os.path.join(SHARED, "houdini15_fog_sphere_filever223.vdb"), []),
    ("Houdini 20.5 `density[0]`", os.path.join(SHARED, "houdini20.5_three_grids_same_name_density.vdb"), []),
    ("Houdini 20.5 `density[2]`", os.path.join(SHARED, "houdini20.5_three_grids_same_name_density.vdb"),
     ["--grid", "density[2]"]),
    ("double-precision smoke", os.path.join(SHARED, "openvdb7_double_precision_dense_smoke.vdb"), []),
    ("smoke1", os.path.join(SHARED, "openvdb_sample_smoke1_houdini_lib1.1.vdb"), []),
    ("sample cloud", os.path.join(OUT, "sample_cloud.vdb"), []),
    ("sample cloud, 2 lights, g 0.6", os.path.join(OUT, "sample_cloud.vdb"),
     ["--light", "0.3,0.8,0.52,3", "--light", "-1,0.2,-0.3,1", "--g", "0.6"]),
    ("995^3 fog sphere", os.path.join(OUT, "sphere-1000.vdb"), ["--sigma-s", "0.9", "--sigma-a", "0.1"]),
]


def render(vdb, out, args):
    cmd = [VDBMARCH, "render", vdb, "-o", out, "--threads", "2", "-v"] + args
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode != 0:
        return None, p.stderr.strip().splitlines()[-1] if p.stderr.strip() else f"exit {p.returncode}"
    return wall, p.stderr


def stats(args):
    p = subprocess.run(["oiiotool"] + args + ["--printstats"], capture_output=True, text=True, check=True)
    m = re.search(r"Stats Avg:\s+([-0-9.e+ ]+)\(float\)", p.stdout)
    return [float(x) for x in m.group(1).split()][:3]


def compare(a, ref):
    # Scaled first: oiiotool prints 6 decimals.
    d = stats([a, "--mulc", "1000", ref, "--mulc", "1000", "--sub", "--dup", "--mul"])
    r = stats([ref, "--mulc", "1000", "--dup", "--mul"])
    ma, mr = stats([a, "--mulc", "1000"]), stats([ref, "--mulc", "1000"])
    return math.sqrt(sum(d) / sum(r)), sum(ma) / sum(mr) - 1


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--res", default="320x180")
    ap.add_argument("--spp", default="1")
    ap.add_argument("--only", default="", help="run only cases whose label contains this")
    ap.add_argument("--skip", default="", help="skip cases whose label contains this")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "light_cache_error.md"))
    a = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    sample = os.path.join(OUT, "sample_cloud.vdb")
    if not os.path.exists(sample):
        subprocess.run([MAKE_SAMPLE, sample], check=True, capture_output=True)
    rows = []
    worst = (0.0, 0.0)
    for label, vdb, extra in CASES:
        if (a.only and a.only not in label) or (a.skip and a.skip in label):
            continue
        if not os.path.exists(vdb):
            print(f"skipping {label}: {vdb} not found (bench/sphere.py --generate-only makes the sphere)")
            continue
        base = ["--res", a.res, "--spp", a.spp] + extra
        ref, cached = os.path.join(OUT, "lc-exact.exr"), os.path.join(OUT, "lc-cache.exr")
        t_exact, log_exact = render(vdb, ref, base + ["--light-cache", "off"])
        if t_exact is None:
            print(f"skipping {label}: {log_exact}")
            continue
        t_cache, log = render(vdb, cached, base + ["--light-cache", "on"])
        m = re.search(r"light cache \(([0-9.]+ MiB)\) built in ([0-9.]+) s: ([0-9]+) bricks x lights at "
                      r"8/4/2/1 voxels ([0-9/]+) \(([0-9]+) with the near field\), ([0-9]+) left", log)
        e, dm = compare(cached, ref)
        worst = (max(worst[0], e), max(worst[1], abs(dm)))
        row = (f"| {label} | {100 * e:.3f} % | {100 * dm:+.3f} % | {m.group(3)} | {m.group(4)} | {m.group(5)} | {m.group(6)} | "
               f"{m.group(1)} | {m.group(2)} | {t_cache:.2f} | {t_exact:.2f} | {t_exact / t_cache:.1f}x |")
        print(row, flush=True)
        rows.append(row)
    head = ("| medium | rel. RMSE | mean | bricks x lights | at 8/4/2/1 voxels | near field | exact | cache | build s | "
            "wall on s | wall off s | speed-up |\n|---|---|---|---|---|---|---|---|---|---|---|---|")
    text = (f"Light cache against exact shadow rays, {a.res}, spp {a.spp}, 2 threads "
            f"(`python3 bench/light_cache_error.py --res {a.res} --spp {a.spp}`).\n\n{head}\n" + "\n".join(rows) +
            f"\n\nWorst: relative RMSE {100 * worst[0]:.3f} %, |mean| {100 * worst[1]:.3f} %.\n")
    with open(a.out, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
