#!/usr/bin/env python3
"""Compares two sweep.json files field by field, except the measured times and what is derived
from them (docs/report.md, "Sharding"): every other value must be exactly equal.
usage: compare_sweeps.py MERGED.json WHOLE.json   (exit 0 equal, 1 different)"""
import json
import sys

# Timing fields: measured per point on whichever machine ran it; the Pareto front and the
# equal-error comparisons are computed from them.
TIMING = {"time_ms", "time_ms_spread", "pareto_hbao", "equal_error"}


def diff(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in TIMING:
                continue
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'the second' if k not in a else 'the first'}")
            else:
                diff(a[k], b[k], f"{path}.{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: {len(a)} entries vs {len(b)}")
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, f"{path}[{i}]", out)
    elif type(a) is not type(b) or a != b:
        out.append(f"{path}: {a!r} vs {b!r}")


def main():
    merged, whole = (json.load(open(p)) for p in sys.argv[1:3])
    points = len(whole.get("hbao", [])) + len(whole.get("reference", []))
    out = []
    diff(merged, whole, "sweep", out)
    if points == 0 or points != whole.get("grid_size"):
        out.append(f"the unsharded sweep has {points} points, grid_size {whole.get('grid_size')}")
    for line in out[:20]:
        print(f"compare_sweeps: {line}", file=sys.stderr)
    if out:
        print(f"compare_sweeps: {len(out)} difference(s) between {sys.argv[1]} and {sys.argv[2]}", file=sys.stderr)
        return 1
    print(f"compare_sweeps: {points} points, every quality field equal", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
