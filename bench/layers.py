#!/usr/bin/env python3
"""What model.md §9's output layers cost a render, measured interleaved so that a noisy
machine moves every variant alike: the sample's frame lit by two lights (beauty alone),
with --layers all (scatter, light0, light1, emission, background, transmittance, Z), and
with --layers all on a fire render (the density as its own emission grid, whose terms the
marcher keeps apart too), round after round in turn; then vdb_render of the beauty frame
(matched work as bench/compare.py: lattice shadows at 1 voxel, one light) for scale.
Prints each variant's median and minimum wall time, its ratio to its beauty alone, and the
EXR sizes.
    python3 bench/layers.py [--build build] [--res 640x360] [--rounds 6] [--shadows lattice|exact|cache]
"""
import argparse, os, statistics, subprocess, tempfile, time

ap = argparse.ArgumentParser()
ap.add_argument("--build", default=os.environ.get("VDBMARCH_BUILD", "build"))
ap.add_argument("--res", default="640x360")
ap.add_argument("--rounds", type=int, default=6)
ap.add_argument("--shadows", default="lattice", choices=["lattice", "exact", "cache"])
a = ap.parse_args()
out = tempfile.mkdtemp()
sample = os.path.join(out, "sample.vdb")
subprocess.run([os.path.join(a.build, "vdbmarch_make_sample"), sample], check=True, capture_output=True)
shadows = {"lattice": ["--shadow-estimator", "lattice", "--shadow-step", "1", "--light-cache", "off"],
           "exact": ["--light-cache", "off"], "cache": ["--light-cache", "on"]}[a.shadows]
base = [os.path.join(a.build, "vdbmarch"), "render", sample, "--eye", "0,0.2,12", "--lookat", "0,0.2,0", "--fov", "40",
        "--res", a.res, "--step", "0.5", "--light", "0.3,0.8,0.52,3", "--light", "-0.9,0.2,-0.4,1",
        "--background", "0.02"] + shadows
fire = ["--emission-grid", "density", "--emission-scale", "0.5"]
variants = {
    "beauty": [],
    "--layers all": ["--layers", "all"],
    "fire beauty": fire,
    "fire --layers all": fire + ["--layers", "all"],
}
times = {k: [] for k in variants}
sizes = {}
for r in range(a.rounds + 1):
    for name, extra in variants.items():
        exr = os.path.join(out, name.replace(" ", "_").replace("-", "") + ".exr")
        t = time.perf_counter()
        subprocess.run(base + extra + ["-o", exr], check=True, capture_output=True)
        if r > 0:  # round 0 warms the caches
            times[name].append(time.perf_counter() - t)
        sizes[name] = os.path.getsize(exr)
print(f"sample at {a.res}, two lights, {a.shadows} shadows, {a.rounds} interleaved rounds ({os.cpu_count()} cores)")
for name, ts in times.items():
    ref = statistics.median(times["fire beauty" if name.startswith("fire") else "beauty"])
    print(f"  {name:<20} median {statistics.median(ts):6.3f} s  min {min(ts):6.3f} s  ratio {statistics.median(ts) / ref:5.3f}"
          f"  EXR {sizes[name] / 1e6:6.2f} MB")
if a.shadows == "lattice":
    t = time.perf_counter()
    subprocess.run(["vdb_render", sample, os.path.join(out, "vr.exr"), "-res", a.res, "-translate", "0,0.2,12",
                    "-lookat", "0,0.2,0", "-up", "0,1,0", "-fov", "40", "-step", "0.5", "-shadowstep", "1", "-gain", "0",
                    "-cutoff", "3e-8", "-light", "0.3,0.8,0.52,3,3,3", "-absorb", "0,0,0", "-scatter", "0.05,0.05,0.05"],
                   check=True, capture_output=True)
    vr = time.perf_counter() - t
    lay = statistics.median(times["--layers all"])
    print(f"  vdb_render (one light, beauty only) {vr:6.3f} s (one run): vdbmarch with two lights and all layers "
          f"{vr / lay:4.2f}x faster")
