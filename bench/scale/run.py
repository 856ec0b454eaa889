#!/usr/bin/env python3
"""The scale run: `graspforge library` over a generated folder of objects
(bench/scale/make_objects.py), watched from outside: its resident memory sampled
every 0.25 s, each object's completion time read from its done.json. Prints, per
hundred objects in the order they were made, the grasps per second (that block's
grasps over the time from the block before's last object to its own last) and the
peak resident memory while the block ran; the first and last hundreds side by side;
the GPU devices the run opened (summary.json):

    python bench/scale/run.py OBJECTS OUT [--graspforge target/release/graspforge] [-- library options]
"""

import argparse
import json
import subprocess
import sys
import threading
import time
from pathlib import Path


def rss_kib(pid):
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        return None
    return None


def main():
    argv = sys.argv[1:]
    extra = []
    if "--" in argv:
        extra = argv[argv.index("--") + 1 :]
        argv = argv[: argv.index("--")]
    p = argparse.ArgumentParser()
    p.add_argument("objects", type=Path)
    p.add_argument("out", type=Path)
    p.add_argument("--graspforge", default="target/release/graspforge")
    p.add_argument("--block", type=int, default=100)
    a = p.parse_args(argv)
    cmd = [a.graspforge, "library", str(a.objects), "-o", str(a.out), "--json", *extra]
    start = time.monotonic()
    wall0 = time.time()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    samples = []
    stop = threading.Event()

    def sample():
        while not stop.is_set():
            r = rss_kib(proc.pid)
            if r is not None:
                samples.append((time.time(), r))
            time.sleep(0.25)

    t = threading.Thread(target=sample)
    t.start()
    out, _ = proc.communicate()
    stop.set()
    t.join()
    seconds = time.monotonic() - start
    if proc.returncode != 0:
        sys.exit(f"graspforge library failed ({proc.returncode})")
    summary = json.loads(out.strip().splitlines()[-1])
    done = []
    for d in (a.out / "objects").iterdir():
        m = d / "done.json"
        if m.is_file():
            marker = json.loads(m.read_text())
            done.append((m.stat().st_mtime, marker["grasps"], marker["id"]))
    done.sort()
    blocks = []
    previous_end = wall0
    for b in range(0, len(done), a.block):
        chunk = done[b : b + a.block]
        end = chunk[-1][0]
        grasps = sum(g for _, g, _ in chunk)
        peak = max((r for w, r in samples if previous_end <= w <= end), default=0)
        blocks.append(
            {
                "objects": f"{b + 1}-{b + len(chunk)}",
                "grasps": grasps,
                "seconds": round(end - previous_end, 2),
                "grasps_per_s": round(grasps / max(end - previous_end, 1e-9), 3),
                "peak_rss_mib": round(peak / 1024, 1),
            }
        )
        previous_end = end
    first, last = blocks[0], blocks[-1]
    report = {
        "command": " ".join(cmd),
        "objects": summary["objects"],
        "failed": summary["failed"],
        "grasps": summary["grasps"],
        "seconds": round(seconds, 1),
        "gpu_devices_opened": summary["gpu_devices_opened"],
        "blocks": blocks,
        "last_over_first_grasps_per_s": round(last["grasps_per_s"] / first["grasps_per_s"], 3),
        "last_over_first_peak_rss": round(last["peak_rss_mib"] / first["peak_rss_mib"], 3),
        "shortfalls": len(summary.get("shortfalls", [])),
    }
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
