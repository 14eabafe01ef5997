#!/usr/bin/env python3
"""What the viewer's panel costs: `ssdo view --log-timings` under its own Xvfb display at
SIZE, with the panel shown and hidden in turn, ROUNDS times for SECONDS each (the
machine's drift over minutes falls on both alike), each run's once-a-second GPU timings
after a few of warm-up: the frame, and the overlay pass that draws the panel. Prints the
medians over all runs, and the median of the rounds' ratios of the frame shown to the
frame hidden: the lines scripts/results.py reads.

    scripts/viewer_timings.py SSDO SIZE SECONDS ROUNDS
"""

import os
import re
import statistics
import subprocess
import sys
import time

WARMUP_LINES = 3


def free_display():
    for n in range(90, 190):
        if not os.path.exists(f"/tmp/.X11-unix/X{n}") and not os.path.exists(f"/tmp/.X{n}-lock"):
            return n
    sys.exit("viewer_timings: no free X display number")


def run(ssdo, size, seconds, display, panel):
    env = dict(os.environ, DISPLAY=f":{display}")
    cmd = [ssdo, "view", "--size", size, "--log-timings", "--accumulate", "1"] + (["--panel"] if panel else [])
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    frames, overlays = [], []
    deadline = time.monotonic() + seconds
    seen = 0
    assert proc.stdout is not None
    for line in proc.stdout:
        m = re.match(r"\[ssdo\] GPU ms: frame ([\d.]+); (.*)", line)
        if m:
            seen += 1
            if seen > WARMUP_LINES:
                passes = dict((name, float(ms)) for name, ms in re.findall(r"(\w+) ([\d.]+)", m.group(2)))
                frames.append(float(m.group(1)))
                overlays.append(passes.get("overlay", 0.0))
        if time.monotonic() > deadline:
            break
    proc.terminate()
    proc.wait(timeout=30)
    if len(frames) < 3:
        sys.exit(f"viewer_timings: only {len(frames)} timing lines from {' '.join(cmd)}")
    return statistics.median(frames), statistics.median(overlays), len(frames)


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    ssdo, size, seconds, rounds = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
    display = free_display()
    xvfb = subprocess.Popen(["Xvfb", f":{display}", "-screen", "0", "1920x1200x24", "-nolisten", "tcp", "-r"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    runs = {True: [], False: []}
    try:
        time.sleep(1.0)
        for _ in range(rounds):
            for panel in (True, False):
                runs[panel].append(run(ssdo, size, seconds, display, panel))
    finally:
        xvfb.terminate()
        xvfb.wait()
    print(f"size {size}, {rounds} rounds of {seconds:.0f} s shown and {seconds:.0f} s hidden, "
          "medians of the once-a-second GPU timings")
    for panel, name in ((True, "shown"), (False, "hidden")):
        frame = statistics.median(r[0] for r in runs[panel])
        overlay = statistics.median(r[1] for r in runs[panel])
        n = sum(r[2] for r in runs[panel])
        print(f"panel {name}: frame {frame:.3f} ms, overlay {overlay:.3f} ms ({100 * overlay / frame:.2f} % of the frame), {n} samples")
    ratios = [s[0] / h[0] for s, h in zip(runs[True], runs[False])]
    print(f"frame shown / hidden: median {statistics.median(ratios):.3f} (rounds {', '.join(f'{r:.3f}' for r in ratios)})")


if __name__ == "__main__":
    main()
