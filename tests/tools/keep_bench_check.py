#!/usr/bin/env python3
"""tools/bench/keep_bench.py against a real benchmark run: bench_world's clearance query twice, kept in a
folder whose table names the revision and machine the binary reported and holds one row of 2 repetitions;
a run that measures nothing writes nothing and fails.

  keep_bench_check.py SOURCE_DIR BIN_DIR
"""
import json
import os
import subprocess
import sys
import tempfile

source, bin_dir = sys.argv[1], sys.argv[2]
keep = os.path.join(source, "tools", "bench", "keep_bench.py")
failures = []


def check(condition, what):
    if not condition:
        failures.append(what)


with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "world")
    run = subprocess.run([sys.executable, keep, "--out", out, "--title", "the simulator", "--", os.path.join(bin_dir, "bench_world"),
                          "--benchmark_filter=BM_Clearance", "--benchmark_min_time=0.01", "--benchmark_repetitions=2"],
                         capture_output=True, text=True)
    check(run.returncode == 0, f"keep_bench.py exited {run.returncode}: {run.stderr}")
    if run.returncode == 0:
        table = open(os.path.join(out, "table.md"), encoding="utf-8").read()
        result = json.load(open(os.path.join(out, "results.json"), encoding="utf-8"))
        context = result["context"]
        check(table.startswith("# the simulator\n"), "the title")
        check(context.get("revision") and f"at revision {context['revision']};" in table, "the binary's revision in the header")
        check(context.get("machine") and context["machine"] in table, "the machine in the header")
        rows = [line for line in table.splitlines() if line.startswith("| `BM_Clearance`")]
        check(len(rows) == 1 and rows[0].split(" | ")[1] == "2", f"one row of 2 repetitions: {rows}")
        check("queries/s" in table, "the benchmark's counter as a column")
        check(result["written"]["command"].endswith("--benchmark_repetitions=2"), "the command in results.json")
        check(not [f for f in os.listdir(out) if f.endswith(".partial")], "no .partial left")
    empty = os.path.join(tmp, "nothing")
    run = subprocess.run([sys.executable, keep, "--out", empty, "--", os.path.join(bin_dir, "bench_world"), "--benchmark_filter=NoSuch"],
                         capture_output=True, text=True)
    check(run.returncode != 0 and "nothing written" in run.stderr, f"a run of no benchmark fails: {run.returncode} {run.stderr}")
    check(not os.path.exists(empty), "a run of no benchmark writes nothing")
    run = subprocess.run([sys.executable, keep, "--out", empty], capture_output=True, text=True)
    check(run.returncode == 2, "no command: usage, exit 2")

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
