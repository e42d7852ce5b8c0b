#!/usr/bin/env python3
"""Large-volume benchmark: a 995^3-voxel fog sphere rendered at HD and 8K.

Run from the repository root after building (scripts/setup.sh):
    python3 bench/sphere.py                      # dim 1000, 1920x1080 and 7680x4320
    python3 bench/sphere.py --dim 200 --res 320x180          # a quick check of the script
    python3 bench/sphere.py --res 3840x2160 --extra="--light-cache --threads 2"
    python3 bench/sphere.py --generate-only                  # only make (or find) the volume

The volume is OpenVDB's own `vdb_tool -sphere dim=D -ls2fog -write` (Debian
`libopenvdb-tools`): a level-set sphere of D voxels across (a 995^3-voxel active box for
D = 1000) turned into a fog volume, density 1 inside and a 3-voxel ramp at the surface. It is
cached as bench/out/sphere-D.vdb (about 2 GB for D = 1000) and generated again only when
missing; generation time, peak memory and file size are printed and recorded.

Each resolution is one whole-process run of
    $VDBMARCH_BUILD/vdbmarch render sphere-D.vdb --sigma-s 0.9 --sigma-a 0.1 --half
        --res WxH --preview bench/out/sphere-D-WxH.png -v [--extra ...]
(VDBMARCH_BUILD defaults to build/). Its -v lines (progress included) are echoed as they come.
Wall time is the process's; peak RSS is that child's own ru_maxrss (os.wait4), so runs do not
inherit each other's peak; grid memory, camera and shadow samples, samples/s and the light
cache's size and build time are parsed from the -v lines. The markdown table is printed and
written to bench/out/sphere.md (--out to change).

Note: at the time of writing the 7680x4320 render of the D = 1000 sphere takes hours on
2 cores with exact shadow rays; check the script with --dim 200 and a small --res first.
"""
import argparse, os, platform, re, shlex, subprocess, sys, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.environ.get("VDBMARCH_BUILD", os.path.join(ROOT, "build"))
VDBMARCH = os.path.join(BUILD, "vdbmarch")
OUT = os.path.join(ROOT, "bench", "out")
GiB, MiB = 1024.0 ** 3, 1024.0 ** 2


def run_measured(cmd, echo_prefix=""):
    """Runs cmd with stdout discarded and stderr echoed line by line; returns
    (exit code, wall seconds, peak RSS bytes of this child, stderr text)."""
    start = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, bufsize=1)
    lines = []
    for line in p.stderr:
        lines.append(line)
        sys.stderr.write(echo_prefix + line)
        sys.stderr.flush()
    p.stderr.close()
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - start
    p.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
    return p.returncode, wall, usage.ru_maxrss * 1024, "".join(lines)


def machine():
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            m = re.search(r"model name\s*:\s*(.+)", f.read())
            cpu = m.group(1).strip() if m else cpu
    except OSError:
        pass
    mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / GiB
    return f"{cpu}, {os.cpu_count()} cores, {mem:.1f} GiB RAM"


def sphere(dim):
    """The cached sphere file and, when it had to be generated now, (seconds, peak RSS bytes)."""
    path = os.path.join(OUT, f"sphere-{dim}.vdb")
    if os.path.exists(path):
        return path, None
    os.makedirs(OUT, exist_ok=True)
    # vdb_tool picks the format from the extension: the temporary ends in .vdb too, and is
    # renamed only when complete, so an interrupted run never leaves a partial cache.
    partial = os.path.join(OUT, f"sphere-{dim}.partial.vdb")
    cmd = ["vdb_tool", "-sphere", f"dim={dim}", "-ls2fog", "-write", partial]
    print(f"generating {path}: {' '.join(cmd)}", file=sys.stderr)
    code, wall, rss, err = run_measured(cmd, "vdb_tool: ")
    if code != 0 or not os.path.exists(partial):
        sys.exit(f"vdb_tool failed ({code}): {' '.join(cmd)}\n{err}")
    os.replace(partial, path)
    return path, (wall, rss)


def parse(log):
    def find(pattern, group=1, conv=float):
        m = re.search(pattern, log)
        return conv(m.group(group)) if m else None

    return {
        "grid_mib": find(r"loaded grid .* active voxels, ([0-9.]+) MiB in memory"),
        "voxels": find(r"loaded grid .*: (\d+) active voxels", conv=int),
        "traversal": find(r"traversal: (\w+)", conv=str),
        "render_s": find(r"rendered \d+x\d+ spp \d+ in ([0-9.]+) s"),
        "samples_per_s": find(r"rays/s, ([0-9.e+-]+) samples/s"),
        "camera": find(r"\((\d+) camera \+ \d+ shadow samples\)", conv=int),
        "shadow": find(r"\(\d+ camera \+ (\d+) shadow samples\)", conv=int),
        "cache_mib": find(r"light cache \(([0-9.]+) MiB\) built in"),
        "cache_s": find(r"light cache \([0-9.]+ MiB\) built in ([0-9.]+) s"),
    }


def size_text(b):
    return f"{b / GiB:.2f} GiB" if b >= GiB else f"{b / MiB:.1f} MiB"


def fmt(v, spec):
    return "–" if v is None else format(v, spec)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dim", type=int, default=1000, help="vdb_tool -sphere dim (default 1000: 995^3 voxels)")
    ap.add_argument("--res", default="1920x1080,7680x4320", help="comma-separated WxH list")
    ap.add_argument("--extra", default="", help="more vdbmarch flags, one shell-quoted string: --extra=\"--light-cache --spp 4\"")
    ap.add_argument("--out", default=os.path.join(OUT, "sphere.md"), help="the markdown table")
    ap.add_argument("--generate-only", action="store_true", help="make (or find) the volume, render nothing")
    args = ap.parse_args()
    if not os.access(VDBMARCH, os.X_OK):
        sys.exit(f"{VDBMARCH} not found: build first (scripts/setup.sh) or set VDBMARCH_BUILD")
    resolutions = [r.strip() for r in args.res.split(",") if r.strip()]
    for r in resolutions:
        if not re.fullmatch(r"\d+x\d+", r):
            sys.exit(f"--res {r}: expected WxH")
    extra = shlex.split(args.extra)

    vdb, generated = sphere(args.dim)
    size = os.path.getsize(vdb)
    notes = [f"Machine: {machine()}.",
             f"Volume: `vdb_tool -sphere dim={args.dim} -ls2fog`, {os.path.relpath(vdb, ROOT)}, {size_text(size)}"
             + (f", generated in {generated[0]:.1f} s at {size_text(generated[1])} peak RSS." if generated
                else " (cached).")]
    if args.generate_only:
        print("\n".join(notes))
        return

    rows = []
    for res in resolutions:
        png = os.path.join(OUT, f"sphere-{args.dim}-{res}.png")
        exr = os.path.join(OUT, f"sphere-{args.dim}-{res}.exr")
        cmd = [VDBMARCH, "render", vdb, "-o", exr, "--sigma-s", "0.9", "--sigma-a", "0.1", "--half",
               "--res", res, "--preview", png, "-v"] + extra
        print(" ".join(shlex.quote(c) for c in cmd), file=sys.stderr)
        code, wall, rss, log = run_measured(cmd)
        if code != 0:
            sys.exit(f"vdbmarch failed ({code}) at {res}")
        rows.append((res, wall, rss, parse(log)))

    flags = "--sigma-s 0.9 --sigma-a 0.1 --half --preview PNG -v" + (" " + args.extra if args.extra else "")
    head = ["resolution", "wall s", "peak RSS GiB", "grid MiB", "traversal", "render s", "camera samples",
            "shadow samples", "samples/s", "light cache"]
    lines = ["# Fog sphere benchmark", "", *notes, "",
             f"`vdbmarch render sphere-{args.dim}.vdb {flags}`", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for res, wall, rss, v in rows:
        cache = "–" if v["cache_mib"] is None else f"{v['cache_mib']:.0f} MiB in {v['cache_s']:.1f} s"
        lines.append("| " + " | ".join([
            res, f"{wall:.1f}", f"{rss / GiB:.2f}", fmt(v["grid_mib"], ".1f"), v["traversal"] or "–",
            fmt(v["render_s"], ".1f"), fmt(v["camera"], "d"), fmt(v["shadow"], "d"), fmt(v["samples_per_s"], ".3g"),
            cache]) + " |")
    text = "\n".join(lines) + "\n"
    print(text)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as f:
        f.write(text)
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
