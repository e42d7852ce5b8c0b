#!/usr/bin/env python3
"""Shadow-estimator bias: image means of `lattice` shadows at shadow steps 1, 0.5, 0.25
against the `exact` estimator (model.md §6), on small and large media.

Run from the repository root after building:
    python3 bench/shadow_bias.py [--res 320x180] [--spp 16] [--out bench/shadow_bias.md]
Every render of one medium uses the same camera, seed and camera step, so the camera
rays and their jitter are identical: the differences are the shadow estimators' alone.
Also reports the wall time of each render (2 threads), for the cost of `exact`.
"""
import argparse, os, re, subprocess, sys, time

from compare import MAKE_SAMPLE, OUT, ROOT, SHARED, VDBMARCH  # the same paths and VDBMARCH_BUILD

# (label, file, extra flags): media about 10 voxels across, then large ones.
CASES = [
    ("Blender smoke `density` (small)", os.path.join(SHARED, "blender_mantaflow_smoke_lib8_24grids_0001.vdb"), []),
    ("Houdini 15 fog sphere (small)", os.path.join(SHARED, "houdini15_fog_sphere_filever223.vdb"), []),
    ("Houdini 20.5 `density[0]` (small)", os.path.join(SHARED, "houdini20.5_three_grids_same_name_density.vdb"), []),
    ("double-precision smoke (large)", os.path.join(SHARED, "openvdb7_double_precision_dense_smoke.vdb"), []),
    ("smoke1 (large)", os.path.join(SHARED, "openvdb_sample_smoke1_houdini_lib1.1.vdb"), []),
    ("sample cloud (large)", os.path.join(OUT, "sample_cloud.vdb"), []),
]


def render(vdb, out, args, extra):
    cmd = [VDBMARCH, "render", vdb, "-o", out, "--threads", "2", "-v"] + args + extra
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode != 0:
        sys.exit(f"failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr}")
    m = re.search(r"\(([0-9]+) camera \+ ([0-9]+) shadow samples\)", p.stderr)
    return wall, (int(m.group(2)) if m else 0)


def means(path):
    # oiiotool prints stats with 6 decimals: scale first so small means keep their digits.
    p = subprocess.run(["oiiotool", path, "--mulc", "1e6", "--printstats"], capture_output=True, text=True, check=True)
    m = re.search(r"Stats Avg:\s+([-0-9.e+ ]+)\(float\)", p.stdout)
    return [float(x) * 1e-6 for x in m.group(1).split()][:3]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--res", default="320x180")
    ap.add_argument("--spp", default="16")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "shadow_bias.md"))
    a = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    if not os.path.exists(CASES[-1][1]):
        subprocess.run([MAKE_SAMPLE, CASES[-1][1]], check=True, capture_output=True)
    rows = []
    for label, vdb, extra in CASES:
        if not os.path.exists(vdb):
            print(f"skipping {label}: {vdb} not found")
            continue
        base = ["--res", a.res, "--spp", a.spp]
        ref = os.path.join(OUT, "bias-exact.exr")
        t_exact, n_exact = render(vdb, ref, base + ["--shadow-estimator", "exact"], extra)
        m_exact = means(ref)
        row = [label, f"{t_exact:.2f} s"]
        for hs in ("1", "0.5", "0.25"):
            out = os.path.join(OUT, f"bias-lattice-{hs}.exr")
            t, _ = render(vdb, out, base + ["--shadow-estimator", "lattice", "--shadow-step", hs], extra)
            m = means(out)
            rel = [100 * (x / y - 1) if y > 0 else 0 for x, y in zip(m, m_exact)]
            row.append("{:+.3f} / {:+.3f} / {:+.3f} % ({:.2f} s)".format(*rel, t))
        rows.append(row)
        print(" | ".join(row), flush=True)
    with open(a.out, "w") as f:
        f.write(f"# Shadow-estimator bias ({a.res}, spp {a.spp}, defaults otherwise, 2 threads)\n\n")
        f.write("Image mean of `lattice` relative to `exact` (R / G / B), and wall time per render.\n\n")
        f.write("| medium | exact | lattice step 1 | lattice step 0.5 | lattice step 0.25 |\n|---|---|---|---|---|\n")
        for r in rows:
            f.write("| " + " | ".join(r) + " |\n")
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
