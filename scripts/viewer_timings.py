#!/usr/bin/env python3
"""What the viewer's panel costs: `ssdo view --log-timings` under its own Xvfb display at
SIZE for SECONDS with the panel shown, then as long with it hidden, each reporting the
median of its once-a-second GPU timings (the first few left out as warm-up): the frame,
and the overlay pass that draws the panel. Prints the lines scripts/results.py reads.

    scripts/viewer_timings.py SSDO SIZE SECONDS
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
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    ssdo, size, seconds = sys.argv[1], sys.argv[2], float(sys.argv[3])
    display = free_display()
    xvfb = subprocess.Popen(["Xvfb", f":{display}", "-screen", "0", "1920x1200x24", "-nolisten", "tcp", "-r"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(1.0)
        shown = run(ssdo, size, seconds, display, True)
        hidden = run(ssdo, size, seconds, display, False)
    finally:
        xvfb.terminate()
        xvfb.wait()
    print(f"size {size}, {seconds:.0f} s each, medians of the once-a-second GPU timings")
    for name, (frame, overlay, n) in (("shown", shown), ("hidden", hidden)):
        print(f"panel {name}: frame {frame:.3f} ms, overlay {overlay:.3f} ms ({100 * overlay / frame:.2f} % of the frame), {n} samples")


if __name__ == "__main__":
    main()
