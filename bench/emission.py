#!/usr/bin/env python3
"""What emission (model.md §8) costs a render, measured interleaved so that a noisy machine
moves every variant alike: the sample's frame without it, with the density as its own
emission grid, with a temperature grid too (blackbody), and with a colour grid of three
channels, round after round in turn; then vdb_render of the plain frame (matched work as
bench/compare.py: lattice shadows at 1 voxel) for scale. Prints each variant's median
and minimum wall time and its median ratio to the plain frame.
    python3 bench/emission.py [--build build] [--res 320x180] [--rounds 8] [--shadows lattice|exact|cache]
"""
import argparse, os, statistics, subprocess, tempfile, time

ap = argparse.ArgumentParser()
ap.add_argument("--build", default=os.environ.get("VDBMARCH_BUILD", "build"))
ap.add_argument("--res", default="320x180")
ap.add_argument("--rounds", type=int, default=8)
ap.add_argument("--shadows", default="lattice", choices=["lattice", "exact", "cache"])
a = ap.parse_args()
out = tempfile.mkdtemp()
sample = os.path.join(out, "sample.vdb")
subprocess.run([os.path.join(a.build, "vdbmarch_make_sample"), sample], check=True, capture_output=True)
shadows = {"lattice": ["--shadow-estimator", "lattice", "--shadow-step", "1", "--light-cache", "off"],
           "exact": ["--light-cache", "off"], "cache": ["--light-cache", "on"]}[a.shadows]
base = [os.path.join(a.build, "vdbmarch"), "render", sample, "--eye", "0,0.2,12", "--lookat", "0,0.2,0", "--fov", "40",
        "--res", a.res, "--step", "0.5", "--light", "0.3,0.8,0.52,3", "-o", os.path.join(out, "o.exr")] + shadows
variants = {
    "plain": [],
    "emission = density": ["--emission-grid", "density"],
    "+ temperature = density": ["--emission-grid", "density", "--temperature-grid", "density", "--temperature-scale", "6000"],
    "+ colour (3 grids)": ["--emission-grid", "density", "--temperature-grid", "density",
                           "--color-grid", "density,density,density"],
}
times = {k: [] for k in variants}
for r in range(a.rounds + 1):
    for name, extra in variants.items():
        t = time.perf_counter()
        subprocess.run(base + extra, check=True, capture_output=True)
        if r > 0:  # round 0 warms the caches
            times[name].append(time.perf_counter() - t)
plain = statistics.median(times["plain"])
print(f"sample at {a.res}, {a.shadows} shadows, {a.rounds} interleaved rounds ({os.cpu_count()} cores)")
for name, ts in times.items():
    print(f"  {name:<26} median {statistics.median(ts):6.3f} s  min {min(ts):6.3f} s  ratio {statistics.median(ts) / plain:5.3f}")
if a.shadows == "lattice":
    t = time.perf_counter()
    subprocess.run(["vdb_render", sample, os.path.join(out, "vr.exr"), "-res", a.res, "-translate", "0,0.2,12",
                    "-lookat", "0,0.2,0", "-up", "0,1,0", "-fov", "40", "-step", "0.5", "-shadowstep", "1", "-gain", "0",
                    "-cutoff", "3e-8", "-light", "0.3,0.8,0.52,3,3,3", "-absorb", "0,0,0", "-scatter", "0.05,0.05,0.05"],
                   check=True, capture_output=True)
    vr = time.perf_counter() - t
    print(f"  vdb_render plain           {vr:6.3f} s (one run): plain vdbmarch {vr / plain:4.2f}x faster")
