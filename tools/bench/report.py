#!/usr/bin/env python3
"""Runs every benchmark program of a build and writes build/bench/report.json.

Usage: tools/bench/report.py BUILD_DIR [--filter REGEX]

Each program in BUILD_DIR/bench/benchmarks.txt runs with Google Benchmark's JSON
output into BUILD_DIR/bench/<program>.json. Every user counter whose name is a
figure in tools/bench/figures.json becomes that figure in the report, with its
unit, target and whether it meets it. Figures whose program is not built yet are
listed under "missing" (never invented). Exit 0 when every run succeeded, 1 if a
program failed, 2 on bad usage.
"""
import json
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))  # benchmarks run from the repo root


def main(argv):
    if len(argv) < 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) >= 2 else 2
    build = argv[1]
    pattern = None
    if len(argv) == 4 and argv[2] == "--filter":
        pattern = re.compile(argv[3])
    elif len(argv) != 2:
        print("report.py: usage: report.py BUILD_DIR [--filter REGEX]", file=sys.stderr)
        return 2
    with open(os.path.join(HERE, "figures.json")) as f:
        figures = json.load(f)["figures"]
    listing = os.path.join(build, "bench", "benchmarks.txt")
    try:
        with open(listing) as f:
            programs = [line.strip() for line in f if line.strip()]
    except OSError as e:
        print(f"report.py: {listing}: {e.strerror} (configure the build first)", file=sys.stderr)
        return 2
    if pattern:
        programs = [p for p in programs if pattern.search(p)]

    report = {"figures": {}, "runs": {}, "missing": [], "failed": []}
    failed = False
    for program in programs:
        exe = os.path.join(build, "bin", program)
        out = os.path.join(build, "bench", program + ".json")
        print(f"bench: {program}", file=sys.stderr, flush=True)
        started = time.monotonic()
        env = dict(os.environ, AVS_BIN_DIR=os.path.abspath(os.path.join(build, "bin")))
        run = subprocess.run([exe, "--benchmark_format=console", f"--benchmark_out={out}",
                              "--benchmark_out_format=json"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             text=True, env=env, cwd=REPO)
        report["runs"][program] = {"exit_code": run.returncode, "seconds": round(time.monotonic() - started, 1)}
        if run.returncode != 0:
            failed = True
            report["failed"].append(program)
            sys.stderr.write(run.stdout[-4000:])
            continue
        with open(out) as f:
            results = json.load(f)
        for b in results.get("benchmarks", []):
            for name, value in b.items():
                if name in figures and isinstance(value, (int, float)):
                    report["figures"][name] = {"value": value, "benchmark": b["name"], **figures[name]}
        report["context"] = results.get("context", {})
    for name, spec in figures.items():
        fig = report["figures"].get(name)
        if fig is None:
            report["missing"].append(name)
            continue
        target = spec.get("target")
        if target is not None:
            fig["meets_target"] = fig["value"] <= target if spec.get("better") == "lower" else fig["value"] >= target
    path = os.path.join(build, "bench", "report.json")
    with open(path, "w") as f:
        json.dump(report, f, indent=2, sort_keys=True)
        f.write("\n")
    for name in sorted(report["figures"]):
        fig = report["figures"][name]
        verdict = "" if "meets_target" not in fig else ("  ok" if fig["meets_target"] else "  MISSES target")
        target = f" (target {fig['target']})" if "target" in fig else ""
        print(f"{name:28s} {fig['value']:.4g} {fig['unit']}{target}{verdict}")
    if report["missing"]:
        print("not measured in this run (program not built yet, or filtered out): " + ", ".join(report["missing"]))
    print(f"report: {path}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
