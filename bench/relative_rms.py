#!/usr/bin/env python3
"""Relative RMS difference of two EXR files, flat or deep: sqrt(sum (a - b)^2 / sum b^2)
over every value `oiiotool --dumpdata` prints (all channels; a deep file's every sample),
B the reference. Prints the figure; exits 1 when the files do not hold the same layout
(size, channels, sample counts), 0 otherwise.
    bench/relative_rms.py NEW.exr REFERENCE.exr
"""
import re, subprocess, sys

NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?|[-+]?(?:inf|nan)", re.I)


def values(path):
    text = subprocess.run(["oiiotool", "--dumpdata", path], capture_output=True, text=True, check=True).stdout
    rows = []
    for line in text.splitlines()[1:]:  # the first line names the file
        head, _, data = line.partition(":")
        rows.append((head.strip(), [float(v) for v in NUMBER.findall(data)]))
    return rows


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    a, b = values(sys.argv[1]), values(sys.argv[2])
    if len(a) != len(b) or any(ha != hb or len(va) != len(vb) for (ha, va), (hb, vb) in zip(a, b)):
        print("layout differs")
        return 1
    num = sum((x - y) ** 2 for (_, va), (_, vb) in zip(a, b) for x, y in zip(va, vb))
    den = sum(y * y for _, vb in b for y in vb)
    print("%.3g" % ((num / den) ** 0.5 if den > 0 else (0.0 if num == 0 else float("inf"))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
