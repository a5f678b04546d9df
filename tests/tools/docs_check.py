#!/usr/bin/env python3
"""The documentation against the tree: README.md and docs/*.md.

  docs_check.py REPO_ROOT BIN_DIR

Fails (exit 1, every problem printed) when a relative link or image does not resolve (file, or a heading
anchor of a Markdown file), when a command in a code block names a script or executable that does not
exist, when it passes one of our executables a --flag its --help does not list, or when a report kept in
docs/results/ has a table that does not parse or does not say what it was written from.
"""
import os
import re
import shlex
import subprocess
import sys

root, bin_dir = sys.argv[1], sys.argv[2]
EXECUTABLES = {"collect", "depth_train", "rl_train", "evaluate", "dataset_inspect", "dataset_export", "dataset_merge",
               "world_check", "make_world_assets", "bench_world", "bench_depth", "bench_agent", "bench_evaluate",
               "bench_roofline"}
problems = []
help_cache = {}


def pages():
    yield os.path.join(root, "README.md")
    docs = os.path.join(root, "docs")
    for dirpath, _, files in os.walk(docs):
        for f in sorted(files):
            if f.endswith(".md"):
                yield os.path.join(dirpath, f)


def anchors(path):  # GitHub's heading anchors
    out = set()
    in_code = False
    for line in open(path, encoding="utf-8"):
        if line.startswith("```"):
            in_code = not in_code
        if in_code or not line.startswith("#"):
            continue
        text = line.lstrip("#").strip().lower()
        text = re.sub(r"[^\w\- ]", "", text).replace(" ", "-")
        out.add(text)
    return out


def help_text(tool, sub):
    key = (tool, sub)
    if key not in help_cache:
        args = [os.path.join(bin_dir, tool)] + ([sub] if sub else []) + ["--help"]
        r = subprocess.run(args, capture_output=True, text=True)
        help_cache[key] = r.stdout + r.stderr
    return help_cache[key]


def check_command(page, n, line):
    try:
        words = shlex.split(line, comments=True)
    except ValueError:
        words = line.split()
    while words and (re.match(r"^[A-Z_][A-Z0-9_]*=", words[0]) or words[0] in ("time", "env", "sudo", "nohup")):
        words.pop(0)
    if not words:
        return
    first = words[0]
    where = f"{os.path.relpath(page, root)}:{n}"
    name = os.path.basename(first)
    if first.startswith("build/bin/") or (name in EXECUTABLES and "/" not in first):
        if name not in EXECUTABLES:
            problems.append(f"{where}: {first}: no such executable of this project")
            return
        if not os.access(os.path.join(bin_dir, name), os.X_OK):
            problems.append(f"{where}: {first}: not built in {bin_dir}")
            return
        sub = words[1] if len(words) > 1 and re.match(r"^[a-z][a-z-]*$", words[1]) else ""
        text = help_text(name, sub)
        if sub and "--help" not in line and ("The following argument was not expected" in text or "not a subcommand" in text):
            sub = ""
            text = help_text(name, "")
        common = help_text(name, "") if sub else ""  # the options every subcommand shares are the program's
        for flag in re.findall(r"(?<![\w-])(--[a-z][a-z0-9_-]*)", line):
            if not re.search(re.escape(flag) + r"(?![\w-])", text + common):
                problems.append(f"{where}: {name}{' ' + sub if sub else ''} does not take {flag} (its --help does not list it)")
    elif first.startswith(("tools/", "tests/", "workflow/")):
        if not os.path.exists(os.path.join(root, first)):
            problems.append(f"{where}: {first}: no such file")


for page in pages():
    in_code = False
    base = os.path.dirname(page)
    for n, line in enumerate(open(page, encoding="utf-8"), 1):
        if line.startswith("```"):
            in_code = not in_code
            continue
        if in_code:
            if line.strip() and not line.startswith((" ", "\t")):
                check_command(page, n, line.strip())
            continue
        for target in re.findall(r"!?\[[^\]]*\]\(([^)\s]+)\)", line):
            if re.match(r"^[a-z]+:", target):
                continue
            path, _, anchor = target.partition("#")
            full = os.path.normpath(os.path.join(base, path)) if path else page
            if not os.path.exists(full):
                problems.append(f"{os.path.relpath(page, root)}:{n}: link {target}: {os.path.relpath(full, root)} does not exist")
            elif anchor and full.endswith(".md") and anchor not in anchors(full):
                problems.append(f"{os.path.relpath(page, root)}:{n}: link {target}: no heading #{anchor} in {os.path.relpath(full, root)}")

# The results kept in docs/results/: each report's tables parse (every row as wide as its header) and the
# report says what it was written from and lists the runs or parts behind it; a benchmark table (table.md,
# tools/bench/compare_reference.sh --out) says when, by which command, at which revision, on which machine.
kept = []
for dirpath, _, files in os.walk(os.path.join(root, "docs", "results")):
    kept += [os.path.join(dirpath, name) for name in ("summary.md", "table.md") if name in files]
for path in sorted(kept):
    where = os.path.relpath(path, root)
    text = open(path, encoding="utf-8").read()
    if path.endswith("table.md"):
        if not re.search(r"^Written \S+ by `[^`]+` at revision \S+; .+", text, re.M):
            problems.append(f"{where}: no 'Written <time> by `<command>` at revision <rev>; <machine>' line")
    else:
        if not re.search(r"^Written \S+ from .+", text, re.M):
            problems.append(f"{where}: no 'Written <time> from <source>' line")
        if "## Runs" not in text:
            problems.append(f"{where}: no Runs section (the revisions, machines and dates behind the numbers)")
    width = None
    for n, line in enumerate(text.splitlines(), 1):
        if not line.startswith("|"):
            width = None
            continue
        cells = len(re.findall(r"(?<!\\)\|", line)) - 1
        if width is None:
            width = cells
        elif cells != width:
            problems.append(f"{where}:{n}: a table row of {cells} cells under a header of {width}")

# The README's copies of those reports' tables (tools/results_block.py) are the reports' own.
blocks = subprocess.run([sys.executable, os.path.join(root, "tools", "results_block.py"), "check"], capture_output=True, text=True)
if blocks.returncode != 0:
    problems += [line for line in (blocks.stdout + blocks.stderr).splitlines() if line]

for p in problems:
    print(p)
print(f"docs_check: {len(problems)} problem(s)")
sys.exit(1 if problems else 0)
