"""Batch transfer: ``stx transfer CLIPS... --jobs N`` against the same batch one clip at a time.

Data: the Kinect recordings of ../shared/data/kinect (MSR Action3D, MSR Daily
Activity 3D, MSRC-12, UTKinect: whole recordings of a person's right arm) and
the CMU clips 07_05 and 14_20, human -> motoman, ``--fit-workspace``,
orientation ``free``, with the dictionary and registrations already cached
(one run fills a temporary ``$STX_HOME`` first).

For each of ``--jobs 1`` and ``--jobs N`` (N = 2 and this machine's core
count, when larger), the whole process's wall time, as fresh processes
alternated between the settings (this machine is shared and noisy), median
of ``--repeats`` runs; the speed-up is the ratio of the medians. The
programs the two write must be the same, but for the minute in their
``///DATE`` line: the benchmark fails otherwise.

Run: python benchmarks/bench_transfer_batch.py [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"
KINECT = ["msr_action3d/a01_s01_e01_skeleton3D.txt", "msr_action3d/a05_s01_e01_skeleton3D.txt",
          "msr_action3d/a09_s01_e01_skeleton3D.txt", "msr_action3d/a12_s01_e01_skeleton3D.txt",
          "msr_daily_activity3d/guitar.txt", "msrc12/P1_1_3A_p06.csv",
          "msrc12/P1_1_6A_p19.csv", "msrc12/P1_1_8A_p19.csv", "utkinect/joints_s01_e01.txt"]
CMU = ["07_05.amc", "14_20.amc"]


def clips() -> list:
    return [DATA / "kinect" / name for name in KINECT] + [DATA / "cmu" / name for name in CMU]


def stx_command() -> list:
    exe = Path(sys.executable).with_name("stx")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "stx.cli.main"]


def batch(home: str, out: Path, jobs: int):
    """(wall seconds, JSON report) of one batch as a fresh process."""
    command = stx_command() + ["transfer", *map(str, clips()), "--to", "motoman",
                               "--fit-workspace", "--orientation", "free", "-o", str(out),
                               "--json", "--jobs", str(jobs)]
    start = time.perf_counter()
    done = subprocess.run(command, env={**os.environ, "STX_HOME": home}, capture_output=True,
                          text=True)
    seconds = time.perf_counter() - start
    if done.returncode not in (0, 1, 2) or not done.stdout.strip():
        raise SystemExit(f"stx transfer failed: {done.stderr.strip()[-2000:]}")
    return seconds, json.loads(done.stdout)


def programs(report) -> dict:
    """{clip: [job lines but ///DATE]} of every program the batch wrote (parts included)."""
    texts = {}
    for transfer in report["transfers"]:
        lines = []
        for output in transfer["outputs"]:
            lines += [line for line in Path(output).read_text().splitlines()
                      if not line.startswith("///DATE")]
        texts[transfer["source"]] = lines
    return texts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    settings = sorted({1, 2, os.cpu_count() or 1})
    with tempfile.TemporaryDirectory() as tmp:
        home = os.path.join(tmp, "home")
        seconds, first = batch(home, Path(tmp) / "warm", 1)
        print(f"first run (learns the human dictionary, registers the arms): {seconds:.1f} s; "
              f"{len(first['transfers'])} of {len(clips())} clips written, "
              f"{len(first['failed'])} failed")
        for failure in first["failed"]:
            print(f"  failed: {Path(failure['source']).name}: {failure['error']}")
        expected = programs(first)
        times = {jobs: [] for jobs in settings}
        for repeat in range(args.repeats):
            for jobs in settings:
                seconds, report = batch(home, Path(tmp) / f"jobs{jobs}_{repeat}", jobs)
                if programs(report) != expected:
                    raise SystemExit(f"--jobs {jobs} wrote other programs than --jobs 1")
                times[jobs].append(seconds)
        print(f"\n{len(clips())} clips -> motoman, --fit-workspace, cached, whole process, "
              f"median of {args.repeats} (runs alternated), {os.cpu_count()} cores:")
        base = statistics.median(times[1])
        for jobs in settings:
            median = statistics.median(times[jobs])
            runs = ", ".join(f"{t:.1f}" for t in times[jobs])
            print(f"  --jobs {jobs}: {median:6.1f} s  (runs {runs})  speed-up {base / median:.2f}")
        print("  programs identical to --jobs 1's in every run (but the ///DATE line)")


if __name__ == "__main__":
    main()
