#!/usr/bin/env python3
"""Runs a Google Benchmark binary and keeps what it measured as a results folder:

  tools/bench/keep_bench.py --out docs/results/NAME [--title TEXT] -- build/bin/bench_world ARGS...

The command runs as given, with --benchmark_out added (its console output as usual); NAME/results.json is
the benchmark's own JSON (with the revision and machine the binary put in its context) plus the time and
command, and NAME/table.md its table: per benchmark, the median of the repetitions of the time a call and of
each counter, with the repetitions' range. Both are written to *.partial and renamed; a failed run writes
nothing. Where README.md or a docs page has a block <!-- results NAME -->, tools/results_block.py rewrites it.
"""
import argparse
import datetime
import json
import os
import shlex
import statistics
import subprocess
import sys
import tempfile

root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))

# Google Benchmark's own fields of a run; every other numeric field is a counter.
STANDARD = {"name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions", "repetition_index",
            "threads", "iterations", "real_time", "cpu_time", "time_unit", "aggregate_name", "aggregate_unit",
            "error_occurred", "error_message", "label"}


def number(x):
    if abs(x) >= 100:
        return f"{x:,.0f}"
    if abs(x) >= 10:
        return f"{x:.1f}"
    return f"{x:.3g}"


def cell(values):
    if not values:
        return ""
    median = statistics.median(values)
    if len(values) == 1:
        return number(median)
    return f"{number(median)} [{number(min(values))}-{number(max(values))}]"


def table(runs):
    """Rows of (benchmark, repetitions, time a call, counters...) from the JSON's iteration runs."""
    by_name, counters = {}, []
    for run in runs:
        if run.get("run_type", "iteration") != "iteration" or run.get("error_occurred"):
            continue
        by_name.setdefault(run["run_name"], []).append(run)
        for key, value in run.items():
            if key not in STANDARD and isinstance(value, (int, float)) and key not in counters:
                counters.append(key)
    units = {r[0]["time_unit"] for r in by_name.values()}
    unit = units.pop() if len(units) == 1 else None
    header = ["benchmark", "repetitions", f"{unit} a call" if unit else "time a call"] + counters
    rows = []
    for name, reps in by_name.items():
        time = cell([r["real_time"] for r in reps]) + ("" if unit else " " + reps[0]["time_unit"])
        rows.append([f"`{name}`", str(len(reps)), time] + [cell([r[c] for r in reps if c in r]) for c in counters])
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines) + "\n", len(rows)


def write_atomically(path, text):
    with open(path + ".partial", "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(path + ".partial", path)


def main():
    if "--" not in sys.argv:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    split = sys.argv.index("--")
    parser = argparse.ArgumentParser(description="Run a Google Benchmark binary and keep its results (docs/results/NAME).")
    parser.add_argument("--out", required=True, help="the results folder, e.g. docs/results/world")
    parser.add_argument("--title", default="", help="the table's heading (default: the binary's name)")
    args = parser.parse_args(sys.argv[1:split])
    command = sys.argv[split + 1:]
    if not command:
        parser.error("no benchmark command after --")
    binary = os.path.basename(command[0])
    with tempfile.TemporaryDirectory() as tmp:
        out_json = os.path.join(tmp, "out.json")
        run = subprocess.run(command + [f"--benchmark_out={out_json}", "--benchmark_out_format=json"])
        if run.returncode != 0:
            print(f"keep_bench.py: {binary} exited with {run.returncode}; nothing written", file=sys.stderr)
            return run.returncode
        try:
            result = json.load(open(out_json, encoding="utf-8"))
        except (OSError, ValueError) as e:
            print(f"keep_bench.py: {out_json}: no benchmark JSON ({e}); nothing written", file=sys.stderr)
            return 1
    body, count = table(result.get("benchmarks", []))
    if count == 0:
        print(f"keep_bench.py: {binary} reported no benchmark run (check --benchmark_filter; "
              "--benchmark_report_aggregates_only keeps no single runs); nothing written", file=sys.stderr)
        return 1
    context = result.get("context", {})
    shown = shlex.join([os.path.relpath(command[0], root) if os.path.isabs(command[0]) else command[0]] + command[1:])
    written = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    header = (f"# {args.title or binary}\n\nWritten {written} by `{shown}` at revision {context.get('revision', '?')}; "
              f"{context.get('machine', context.get('host_name', '?'))}. Each cell: the median of the repetitions "
              f"[their range]; counters as the benchmark names them.\n\n")
    os.makedirs(args.out, exist_ok=True)
    result["written"] = {"time": written, "command": shown}
    write_atomically(os.path.join(args.out, "results.json"), json.dumps(result, indent=1) + "\n")
    write_atomically(os.path.join(args.out, "table.md"), header + body)
    print(f"keep_bench.py: {count} benchmarks -> {os.path.join(args.out, 'table.md')}")
    # The README's and the docs pages' copies, where a page has a block for this folder (docs/results/NAME).
    name = os.path.basename(os.path.normpath(args.out))
    if os.path.samefile(os.path.dirname(os.path.abspath(os.path.normpath(args.out))), os.path.join(root, "docs", "results")):
        return subprocess.run([sys.executable, os.path.join(root, "tools", "results_block.py"), "refresh", name]).returncode
    return 0


if __name__ == "__main__":
    sys.exit(main())
