#!/usr/bin/env python3
"""HDDA against the dense DDA by occupancy (issue #25 item 4): which traversal wins where.

Run from the repository root after building (scripts/setup.sh):
    python3 bench/occupancy.py                     # occupancies 0.2 … 100 %, 3 pairs each
    python3 bench/occupancy.py --pairs 5 --res 480x270 --extra="--light-cache off"

Media come from the project's own generator (`vdbmarch_make_sample`): `--scatter N` strews
N noisy puffs through a 16-unit cube (voxel 0.05), so occupancy (active voxels / the box's
lattice points, as `-v` prints it) grows with N up to the generator's 10000 (≈ 20 %); ≈ 50 %
is OpenVDB's fog sphere (`vdb_tool -sphere dim=200 -ls2fog`, Debian libopenvdb-tools), 100 %
`--dense 160`, a fully active block. Each medium is rendered with `--traversal hdda` and `--traversal dda` in turn (a
warm-up each, then PAIRS pairs), whole process, CPU seconds from the child's own rusage;
the table gives the medians, the ratio HDDA/DDA pair by pair (median, min, max) and what
`auto` chooses. The two traversals give the same pixels (model.md §6), which the script
checks on the first pair. Writes bench/out/occupancy.md (--out to change).
"""
import argparse, os, re, statistics, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.environ.get("VDBMARCH_BUILD", os.path.join(ROOT, "build"))
VDBMARCH = os.path.join(BUILD, "vdbmarch")
MAKE_SAMPLE = os.path.join(BUILD, "vdbmarch_make_sample")
OUT = os.path.join(ROOT, "bench", "out")
# Target occupancy (%) -> how the medium is made (the -v line gives the real value): the
# generator's puffs up to its limit of 10000, then OpenVDB's own fog sphere (vdb_tool, the
# medium of bench/sphere.py) and a fully active block.
MEDIA = [(0.2, ["--scatter", "60"]), (1, ["--scatter", "300"]), (5, ["--scatter", "1600"]),
         (10, ["--scatter", "3400"]), (25, ["--scatter", "10000"]), (50, ["vdb_tool", "-sphere", "dim=200"]),
         (100, ["--dense", "160"])]


def cpu_run(cmd):
    """Runs cmd, returns (CPU seconds of the child, its stderr)."""
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"failed ({status}): {' '.join(cmd)}\n{err}")
    return usage.ru_utime + usage.ru_stime, err


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pairs", type=int, default=3)
    ap.add_argument("--res", default="320x180")
    ap.add_argument("--extra", default="--light-cache off", help="more render flags (default: exact shadow rays)")
    ap.add_argument("--out", default=os.path.join(OUT, "occupancy.md"))
    args = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for target, flags in MEDIA:
            vdb = os.path.join(OUT, f"occupancy-{target:g}.vdb")
            if not os.path.exists(vdb):
                part = vdb + ".partial.vdb"
                make = ([*flags, "-ls2fog", "-write", part] if flags[0] == "vdb_tool" else [MAKE_SAMPLE, part, *flags])
                subprocess.run(make, check=True, stdout=subprocess.DEVNULL)
                os.replace(part, vdb)
            base = [VDBMARCH, "render", vdb, "--res", args.res, *args.extra.split()]
            _, err = cpu_run(base + ["-o", os.path.join(tmp, "auto.exr"), "-v"])
            m = re.search(r"traversal: (\w+) .*occupancy ([\d.]+)%", err)
            chosen, occupancy = (m.group(1), float(m.group(2))) if m else ("?", float("nan"))
            times = {"hdda": [], "dda": []}
            for n in range(args.pairs + 1):
                for t in ("hdda", "dda"):
                    sec, _ = cpu_run(base + ["--traversal", t, "-o", os.path.join(tmp, f"{t}.exr")])
                    if n > 0:
                        times[t].append(sec)
                if n == 0:
                    diff = subprocess.run(["oiiotool", "--fail", "0", "--diff", os.path.join(tmp, "hdda.exr"),
                                           os.path.join(tmp, "dda.exr")], capture_output=True, text=True)
                    if "PASS" not in diff.stdout:
                        sys.exit(f"{vdb}: hdda and dda pixels differ\n{diff.stdout}")
            ratios = [h / d for h, d in zip(times["hdda"], times["dda"])]
            rows.append((target, occupancy, " ".join(flags), statistics.median(times["hdda"]),
                         statistics.median(times["dda"]), statistics.median(ratios), min(ratios), max(ratios), chosen))
            print(f"{occupancy:6.2f} % {rows[-1][3]:7.2f} {rows[-1][4]:7.2f} ratio {rows[-1][5]:.3f} auto {chosen}", flush=True)
    lines = [f"HDDA against the dense DDA, `--res {args.res} {args.extra}`, {args.pairs} pairs after a warm-up, "
             "CPU seconds (median); ratio pair by pair.", "",
             "| occupancy | medium | HDDA cpu s | DDA cpu s | HDDA/DDA median | min | max | auto |",
             "|---|---|---|---|---|---|---|---|"]
    for target, occ, flags, h, d, r, lo, hi, chosen in rows:
        lines.append(f"| {occ:.2f} % | `{flags}` | {h:.2f} | {d:.2f} | {r:.3f} | {lo:.3f} | {hi:.3f} | {chosen} |")
    with open(args.out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
