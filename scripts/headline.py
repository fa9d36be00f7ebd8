#!/usr/bin/env python3
"""Every headline figure of the project in one table, for one or several commits measured in one run.

    python3 scripts/headline.py                    # the working tree (build/release)
    python3 scripts/headline.py main~5 HEAD        # two commits side by side, with their ratio
    python3 scripts/headline.py --experiment --build-time OLD HEAD

Figures: the matcher kernel (map_bench, point-poses per second), the simulator's ray casting
(simulation_bench, rays per second, one thread), localization of one simulated day with the masked update
(localization_bench, real-time factor on one core's CPU time), and with --experiment the default 23-day
experiment's stages (wall seconds), with --build-time a clean release build of the CLI and the tests
(wall and CPU seconds). Each measurement runs for every commit before the next measurement starts, so a
change of the machine's load hits all columns alike; the ratio column is last / first.

A commit other than the working tree is checked out in a temporary worktree and built there (release
preset). The simulated day that localization_bench drives is simulated once, by the first commit's CLI,
and shared.
"""
import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
WORK = Path(tempfile.gettempdir()) / "perennial_headline"
BENCHES = ["perennial_cli", "map_bench", "simulation_bench", "localization_bench"]


def say(text):
    print(f"[headline] {text}", file=sys.stderr, flush=True)


def run(cmd, cwd=None, capture=True):
    r = subprocess.run(cmd, cwd=cwd, text=True, capture_output=capture)
    if r.returncode != 0:
        out = (r.stdout or "") + (r.stderr or "")
        raise RuntimeError(f"{' '.join(map(str, cmd))} failed ({r.returncode}):\n{out[-3000:]}")
    return r.stdout


def children_cpu():
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime


class Commit:
    def __init__(self, rev):
        self.rev = rev
        if rev is None:
            self.label = "working tree"
            self.source = ROOT
        else:
            sha = run(["git", "rev-parse", "--short", rev], cwd=ROOT).strip()
            self.label = f"{rev} ({sha})" if rev != sha else sha
            self.source = WORK / sha
            if not self.source.exists():
                WORK.mkdir(parents=True, exist_ok=True)
                run(["git", "worktree", "add", "--detach", str(self.source), sha], cwd=ROOT)
        self.build = self.source / "build" / "release"

    def configure(self, build_dir):
        run(["cmake", "--preset", "release", "-B", str(build_dir)], cwd=self.source)

    def ensure_built(self):
        if not (self.build / "build.ninja").exists():
            self.configure(self.build)
        say(f"building {self.label} ...")
        run(["cmake", "--build", str(self.build), "-j", str(os.cpu_count() or 2), "--target", *BENCHES])

    def tool(self, name):
        p = self.build / ("perennial" if name == "perennial_cli" else f"bench/{name}")
        return p if p.exists() else None


def bench_counter(exe, bench_filter, counter):
    """The best value of a Google Benchmark counter over the benchmarks matching the filter."""
    if exe is None:
        return None
    out = run([str(exe), f"--benchmark_filter={bench_filter}", "--benchmark_format=json"])
    values = [b[counter] for b in json.loads(out)["benchmarks"] if counter in b]
    return max(values) if values else None


def experiment_stages(cli, out_dir):
    t0 = time.monotonic()
    out = run([str(cli), "experiment", "--out", str(out_dir), "--no-reuse"])
    stages = {"experiment, whole (wall s)": time.monotonic() - t0}
    for m in re.finditer(r"^\s{2}(\S.*?)\s+([0-9.]+) s$", out, re.M):
        stages[f"experiment: {m.group(1)} (wall s)"] = float(m.group(2))
    return stages


def clean_build(commit):
    build_dir = WORK / f"clean-{commit.source.name}"
    shutil.rmtree(build_dir, ignore_errors=True)
    commit.configure(build_dir)
    cpu0, t0 = children_cpu(), time.monotonic()
    run(["cmake", "--build", str(build_dir), "-j", str(os.cpu_count() or 2), "--target", "perennial_cli",
         "perennial_tests"])
    wall, cpu = time.monotonic() - t0, children_cpu() - cpu0
    shutil.rmtree(build_dir, ignore_errors=True)
    return wall, cpu


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("revs", nargs="*", help="commits (default: the working tree)")
    ap.add_argument("--experiment", action="store_true", help="also run the default 23-day experiment")
    ap.add_argument("--build-time", action="store_true", help="also time a clean build of the CLI and tests")
    a = ap.parse_args()
    commits = [Commit(r) for r in a.revs] if a.revs else [Commit(None)]
    for c in commits:
        c.ensure_built()
    rows = {}

    def put(name, values):
        rows[name] = values

    say("matcher kernel (map_bench) ...")
    put("matcher kernel, point-poses/s (map_bench)",
        [bench_counter(c.tool("map_bench"), "BM_MatchingIndexFast", "point_poses_per_s") for c in commits])
    say("ray casting (simulation_bench) ...")
    put("simulator rays/s, one thread (simulation_bench)",
        [bench_counter(c.tool("simulation_bench"), "BM_RayCastFullLot", "rays_per_s") for c in commits])

    day = WORK / "day"
    if not (day / "sim" / "day-01").exists():
        say("simulating the default day 1 once ...")
        shutil.rmtree(day, ignore_errors=True)
        run([str(commits[0].tool("perennial_cli")), "simulate", "--days", "1", "--out", str(day / "sim")])
    say("localization of day 1 (localization_bench) ...")
    rtf = []
    for c in commits:
        with tempfile.TemporaryDirectory() as tmp:
            exe = c.tool("localization_bench")
            rtf.append(None if exe is None else localization_rtf(exe, day / "sim" / "day-01", Path(tmp)))
    put("localization, masked update, real-time factor (CPU, one core)", rtf)

    if a.experiment:
        per_commit = []
        for c in commits:
            say(f"experiment with {c.label} ...")
            with tempfile.TemporaryDirectory() as tmp:
                per_commit.append(experiment_stages(c.tool("perennial_cli"), Path(tmp) / "exp"))
        for name in per_commit[0]:
            put(name, [s.get(name) for s in per_commit])
    if a.build_time:
        walls, cpus = [], []
        for c in commits:
            say(f"clean build of {c.label} ...")
            w, u = clean_build(c)
            walls.append(w)
            cpus.append(u)
        put("clean build of CLI + tests, wall s", walls)
        put("clean build of CLI + tests, CPU s", cpus)

    load = os.getloadavg()
    print(f"\nheadline figures, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cores, "
          f"load average {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f}\n")
    header = ["figure"] + [c.label for c in commits] + (["last / first"] if len(commits) > 1 else [])
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for name, values in rows.items():
        cells = [fmt(v) for v in values]
        if len(commits) > 1:
            cells.append(f"{values[-1] / values[0]:.2f}" if values[0] and values[-1] else "-")
        print(f"| {name} | " + " | ".join(cells) + " |")


def localization_rtf(exe, day, tmp):
    """localization_bench builds its own map of the day at the true poses when given none."""
    out = run([str(exe), str(day), "--repeats", "2", "--out", str(tmp)])
    m = re.search(r"^fast \(defaults[^\n]*?\s(\d+)x\s", out, re.M)
    return float(m.group(1)) if m else None


def fmt(v):
    if v is None:
        return "n/a"
    if v >= 1e6:
        return f"{v / 1e6:.1f} M" if v < 1e9 else f"{v / 1e9:.2f} G"
    return f"{v:.1f}"


if __name__ == "__main__":
    try:
        main()
    except RuntimeError as e:
        print(f"headline: {e}", file=sys.stderr)
        sys.exit(1)
