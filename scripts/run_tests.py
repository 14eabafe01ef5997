#!/usr/bin/env python3
"""Runs the test binaries that `cargo test --no-run --message-format=json` built, as many
at a time as the machine has cores (scripts/test without arguments).

`cargo test` runs its binaries one after another, and most of them spend much of their
time on one core (the validation layer, the read-backs, the process of a command-line
test), so that a two-core machine stood half idle for most of the suite. Each binary's
tests still run in its own process, as under `cargo test`, with the threads cargo's
harness gives them. The longest binaries start first (their times are kept from the
last run in target/test-times.tsv; a binary never timed counts as long), so that the
last to finish is a short one.

    scripts/run_tests.py BUILD_JSON

BUILD_JSON: cargo's messages from the build. Prints, for each binary as it ends, a line
with its name and time and the harness's own summary lines ("running N tests", "test
result: ok. N passed; ..."), so that a reader of the log (or a tool that counts cargo's
results) sees every test that ran; for each binary that failed, its whole output; and
the number of tests passed in all. Exits 1 if any failed.
"""

import json
import os
import re
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TIMES = ROOT / "target" / "test-times.tsv"


def test_binaries(build_json):
    """(name, executable) of every test target cargo built, in the order it reported."""
    found = []
    for line in Path(build_json).read_text().splitlines():
        if not line.startswith("{"):
            continue
        message = json.loads(line)
        if message.get("reason") != "compiler-artifact" or not message.get("executable"):
            continue
        if not message.get("profile", {}).get("test"):
            continue
        target = message["target"]
        kind = target["kind"][0]
        name = target["name"] if kind == "test" else f"{target['name']} ({kind})"
        found.append((name, message["executable"]))
    return found


def known_times():
    times = {}
    if TIMES.exists():
        for line in TIMES.read_text().splitlines():
            name, _, seconds = line.rpartition("\t")
            try:
                times[name] = float(seconds)
            except ValueError:
                continue
    return times


def run(binary):
    name, executable = binary
    start = time.monotonic()
    done = subprocess.run([executable, "--quiet"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    return name, done.returncode, time.monotonic() - start, done.stdout.decode(errors="replace")


SUMMARY = re.compile(r"^(running \d+ tests?|test result: .*)$")
PASSED = re.compile(r"^test result: \w+\. (\d+) passed")


def summary_lines(output):
    """The harness's "running N tests" and "test result: ..." lines of one binary."""
    return [line for line in output.splitlines() if SUMMARY.match(line)]


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: scripts/run_tests.py BUILD_JSON")
    binaries = test_binaries(sys.argv[1])
    if not binaries:
        sys.exit("scripts/run_tests.py: cargo built no test binary")
    times = known_times()
    binaries.sort(key=lambda b: -times.get(b[0], float("inf")))
    failed = []
    took = {}
    passed = 0
    start = time.monotonic()
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        for future in as_completed([pool.submit(run, b) for b in binaries]):
            name, code, seconds, output = future.result()
            took[name] = seconds
            lines = summary_lines(output)
            passed += sum(int(m.group(1)) for m in map(PASSED.match, lines) if m)
            print(f"{'ok' if code == 0 else 'FAILED':>6}  {name} ({seconds:.1f} s)", flush=True)
            for line in lines:
                print(line, flush=True)
            if code != 0:
                failed.append((name, output))
    TIMES.parent.mkdir(parents=True, exist_ok=True)
    TIMES.write_text("".join(f"{name}\t{seconds:.2f}\n" for name, seconds in sorted(took.items())))
    for name, output in failed:
        print(f"\n---- {name} ----\n{output}", flush=True)
    total = sum(took.values())
    print(
        f"{len(binaries)} test binaries, {passed} tests passed, in {time.monotonic() - start:.0f} s "
        f"({total:.0f} s their times added)"
    )
    if failed:
        sys.exit(f"failed: {', '.join(name for name, _ in failed)}")


if __name__ == "__main__":
    main()
