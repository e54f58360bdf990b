#!/usr/bin/env python3
"""tools/bench_ab.py: two raystack binaries on the same `raystack bench` command, alternated run by run, and
every figure's speed ratio B/A over the pairs.

    tools/bench_ab.py [--pairs N] BINARY_A BINARY_B -- BENCH_ARGS...
    e.g. tools/bench_ab.py --pairs 3 /tmp/before/raystack build/release/raystack -- --quick --only path

The machines this project is measured on change speed by up to 2x within minutes, so two figures from
runs minutes apart say little (docs/benchmarks.md). Here the runs go A B B A A B ..., each pair gives one
ratio per figure (B's median over A's, both from the bench's --json records, so rates and times alike:
above 1 means B is faster), and the table prints the median ratio with its range over the pairs. Figures
are matched by their records' identifying fields (scene, kind, tracer, rays, threads, ordering, ...).
Needs only Python 3 and the two binaries; the JSON files stay in a temporary folder.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

# Record fields that say which figure a record is, not what was measured.
IDENTITY = ("scene", "kind", "what", "tracer", "reference", "rays", "threads", "ordering", "batch_ordering",
            "from_scene", "from_ordering", "spp", "unit", "image")
# Units where less is faster: their ratios are inverted so that every ratio reads as B's speed over A's.
TIMES = {"s", "ms", "seconds"}


def figures(path):
    with open(path) as f:
        doc = json.load(f)
    out = {}
    for rec in doc.get("records", []):
        median = rec.get("median")
        if not isinstance(median, (int, float)) or median <= 0 or rec.get("status", "ok") != "ok":
            continue
        if rec.get("kind") == "ratio":  # a ratio of two figures of the same run, not a speed
            continue
        key = tuple((k, json.dumps(rec[k], sort_keys=True)) for k in IDENTITY if k in rec)
        out[key] = (float(median), rec.get("unit", ""))
    return out


def run(binary, args, json_path):
    cmd = [binary, "bench", *args, "--json", json_path]
    done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        last = done.stderr.strip().splitlines()[-1:] or ["(no message)"]
        sys.exit(f"bench_ab: {binary} exited with {done.returncode}: {last[0]}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--pairs", type=int, default=3, help="alternated pairs of runs (default 3)")
    parser.add_argument("a", help="binary A (the baseline)")
    parser.add_argument("b", help="binary B")
    parser.add_argument("bench_args", nargs=argparse.REMAINDER, help="-- then the arguments of `raystack bench`")
    options = parser.parse_args()
    args = options.bench_args[1:] if options.bench_args[:1] == ["--"] else options.bench_args
    if "--json" in args:
        sys.exit("bench_ab: leave --json out: each run writes its own")
    for binary in (options.a, options.b):
        if not os.access(binary, os.X_OK):
            sys.exit(f"bench_ab: {binary}: not an executable")
    ratios = {}
    with tempfile.TemporaryDirectory(prefix="bench_ab.") as tmp:
        for p in range(options.pairs):
            order = ("a", "b") if p % 2 == 0 else ("b", "a")
            got = {}
            for which in order:
                path = os.path.join(tmp, f"{which}{p}.json")
                run(getattr(options, which), args, path)
                got[which] = figures(path)
                print(f"bench_ab: pair {p + 1}/{options.pairs}: {which.upper()} done", file=sys.stderr)
            for key, (a, unit) in got["a"].items():
                if key in got["b"]:
                    b = got["b"][key][0]
                    ratios.setdefault(key, []).append(a / b if unit in TIMES else b / a)
    if not ratios:
        sys.exit("bench_ab: the two binaries' runs share no figure")
    print(f"speed B/A, median [min..max] over {options.pairs} alternated pairs; A = {options.a}, B = {options.b}")
    for key in sorted(ratios):
        r = ratios[key]
        name = " ".join(f"{k}={json.loads(v)}" for k, v in key)
        print(f"  {statistics.median(r):6.3f} [{min(r):.3f}..{max(r):.3f}]  {name}")
    medians = [statistics.median(r) for r in ratios.values()]
    print(f"median over {len(medians)} figures: {statistics.median(medians):.3f} "
          f"({min(medians):.3f}..{max(medians):.3f})")


if __name__ == "__main__":
    main()
