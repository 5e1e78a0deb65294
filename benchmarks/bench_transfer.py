"""End-to-end transfer speed and quality (issue 6, requirement 9).

Data: ../shared/data/cmu/13_17.amc (40 s, 4,840 frames at 120 Hz) with its
ASF 13.asf, human -> motoman through the registration chain (human ->
baxter -> motoman), orientation ``free`` (the HP3JC's wrist cannot take the
boxer's hand orientations: ``source`` and ``fixed`` leave frames beyond the
joint limits, which the transfer refuses).

1. Whole process: ``stx transfer 13_17.amc --asf 13.asf --to motoman -o
   OUT.JBI --orientation free --json`` as a fresh process, with the
   dictionary and registrations already cached (one run fills a temporary
   ``$STX_HOME`` first). Median of 5 wall times; target at most 2 s.
2. Where the time goes, in one process (median of 5 per stage), and the CLI's imports
   (``-X importtime``): what the process would take without the retimer.
3. Quality of the dictionary path against the direct transfer on every CMU
   clip: time scale (how much slower than the demonstration the job runs),
   deviation of the job's tool path from the registered target path.
4. Every CMU clip with the hand's orientation: whether the HP3JC's wrist can
   take it (and if not, which joints block), and where it can, the stops and
   duration with the wrist's flips and windings re-chosen and without.

Run: python benchmarks/bench_transfer.py [--quick]
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "cmu"
CLIP, ASF = DATA / "13_17.amc", DATA / "13.asf"
CLIPS = [("07_05", "07"), ("13_17", "13"), ("13_29", "13"), ("14_10", "14"), ("14_20", "14"),
         ("124_01", "124")]
REPEATS = 5


def stx_command() -> list:
    exe = Path(sys.executable).with_name("stx")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "stx.cli.main"]


def whole_process(home: str, out: Path, repeats: int = REPEATS):
    """(median seconds, all seconds, last JSON report) of the CLI as fresh processes."""
    command = stx_command() + ["transfer", str(CLIP), "--asf", str(ASF), "--to", "motoman",
                               "-o", str(out), "--orientation", "free", "--json"]
    env = {**os.environ, "STX_HOME": home}
    times, report = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        done = subprocess.run(command, env=env, capture_output=True, text=True)
        times.append(time.perf_counter() - start)
        if done.returncode != 0:
            raise SystemExit(f"stx transfer failed: {done.stderr.strip()}")
        report = json.loads(done.stdout)
    return statistics.median(times), times, report


def import_seconds(home: str, out: Path, repeats: int = 3) -> float:
    """Median seconds the CLI's transfer spends importing modules (``-X importtime``: the
    sum of the top-level imports' cumulative times), fresh processes."""
    exe = Path(sys.executable).with_name("stx")
    script = [str(exe)] if exe.exists() else ["-m", "stx.cli.main"]
    command = [sys.executable, "-X", "importtime", *script, "transfer", str(CLIP), "--asf",
               str(ASF), "--to", "motoman", "-o", str(out), "--orientation", "free", "--json"]
    env = {**os.environ, "STX_HOME": home}
    totals = []
    for _ in range(repeats):
        done = subprocess.run(command, env=env, capture_output=True, text=True)
        micros = 0
        for line in done.stderr.splitlines():
            if line.startswith("import time:") and "|" in line:
                _, cumulative, name = line.split("|", 2)
                if not name.startswith("  ") and cumulative.strip().isdigit():
                    micros += int(cumulative)  # a top-level import: its children included
        totals.append(micros / 1e6)
    return statistics.median(totals)


def stages(home: str, out: Path, repeats: int = REPEATS) -> dict:
    """Median seconds per stage of one in-process transfer."""
    os.environ["STX_HOME"] = home
    import numpy as np

    from stx.plugins import transfer as T

    tr = T.Transfer()
    timings: dict = {}

    def timed(name, fn):
        start = time.perf_counter()
        value = fn()
        timings.setdefault(name, []).append(time.perf_counter() - start)
        return value

    for _ in range(repeats):
        rec = timed("read + clean the clip", lambda: tr.load(CLIP, asf=ASF))
        src = tr.source_platform(rec)
        dst = tr.registry.platform("motoman")
        controller = tr.registry.controller(dst)
        s2t, chain = timed("registration chain (cached)", lambda: tr.chain(src, dst))
        path, _ = timed("encode + decode (dictionary, DMPs)", lambda: tr.reproduce(rec, src))
        target = path.transformed(s2t, dst.name)
        joints, _ = timed("IK (free)", lambda: controller.ik(target, orientation="free"))
        trajectory, _ = timed("thin + retime", lambda: T.retime_for(dst, joints))
        outputs = timed("write the job", lambda: controller.write(trajectory, out))
        timed("read back + deviation", lambda: T.written_deviation(
            dst, controller.read(Path(outputs[0])).positions, target))  # both ways
    return {name: float(np.median(values)) for name, values in timings.items()}


def quality(home: str, folder: Path) -> list:
    """Per clip: (clip, method, time_scale, max deviation mm, joint step, seconds) rows."""
    os.environ["STX_HOME"] = home
    from stx.plugins.transfer import Transfer

    tr = Transfer()
    rows = []
    for clip, subject in CLIPS:
        rec = tr.load(DATA / f"{clip}.amc", asf=DATA / f"{subject}.asf")
        for direct in (False, True):
            start = time.perf_counter()
            try:
                result = tr.run(rec, "motoman", folder / f"Q{clip.replace('_', '')}.JBI",
                                direct=direct, orientation="free", fit_workspace=True)
            except Exception as exc:  # noqa: BLE001 - reported, the table goes on
                rows.append((clip, "direct" if direct else "dictionary", str(exc)[:60]))
                continue
            r = result.report
            rows.append((clip, r["method"], r["time_scale"], r["max_deviation"] * 1000,
                         r["largest_joint_step"], r["stops"], time.perf_counter() - start))
    return rows


def hand_orientation(home: str, folder: Path) -> list:
    """Per clip, with the hand's orientation (``source``, --fit-workspace): (clip, variant,
    fit scale, stops, duration s, largest joint step rad, excursion mm) rows, or (clip,
    variant, error).
    Each clip twice: as stx chooses the HP3JC's wrist, and without re-choosing the flip
    and the R/T windings after the branch choice (the ablation of
    ``branches._fewest_wrist_jumps``)."""
    os.environ["STX_HOME"] = home
    from stx.adapters.motoman import branches
    from stx.core.errors import StxError
    from stx.plugins.transfer import Transfer

    tr = Transfer()
    rechoose = branches._fewest_wrist_jumps
    rows = []
    for clip, subject in CLIPS:
        rec = tr.load(DATA / f"{clip}.amc", asf=DATA / f"{subject}.asf")
        for variant in ("stx", "no re-choice"):
            branches._fewest_wrist_jumps = rechoose if variant == "stx" else (
                lambda geom, solutions, ok, given, first=None: given)
            try:
                # no excursion bound: the table shows how far the flips swing the tool
                result = tr.run(rec, "motoman", folder / f"H{clip.replace('_', '')}.JBI",
                                orientation="source", fit_workspace=True, max_excursion=None)
            except StxError as exc:
                why = str(exc)
                for advice in ("--fit-workspace: no scale and shift found that the arm reaches; ",
                               "; --orientation free leaves the orientation open",
                               "; nor does bisection with the IK find one"):
                    why = why.replace(advice, "")
                rows.append((clip, variant, why))
                break         # the wrist's choice comes after the reach: both would fail
            finally:
                branches._fewest_wrist_jumps = rechoose
            r = result.report
            rows.append((clip, variant, r["fit_workspace"]["scale_factor"], r["stops"],
                         r["duration"], r["largest_joint_step"], 1000 * r["excursion"]["max"]))
    return rows


def main(quick: bool = False):
    if not CLIP.exists():
        raise SystemExit(f"{CLIP} not found (the benchmark reads ../shared/data)")
    with tempfile.TemporaryDirectory() as home, tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "BOX.JBI"
        start = time.perf_counter()
        whole_process(home, out, repeats=1)
        print(f"first run (learns the human dictionary, registers human->baxter and "
              f"motoman->baxter): {time.perf_counter() - start:.1f} s")
        median, times, report = whole_process(home, out)
        print(f"\nstx transfer 13_17.amc --to motoman --orientation free, cached, whole process "
              f"(median of {REPEATS}): {median:.2f} s  (target <= 2 s; runs "
              + ", ".join(f"{t:.2f}" for t in times) + ")")
        print(f"  {report['frames']} frames, reachable {report['reachable_fraction']:.1%}, "
              f"time scale {report['time_scale']:.2f}, deviation max "
              f"{report['max_deviation'] * 1000:.2f} mm rms {report['rms_deviation'] * 1000:.2f} mm, "
              f"largest joint step {report['largest_joint_step']:.4f} rad, "
              f"{report['waypoints']} waypoints retimed, {len(report['outputs'])} job files")
        print("\nwhere the time goes (in one process, median of 5; the CLI adds imports):")
        timings = stages(home, out)
        for name, seconds in timings.items():
            print(f"  {name:40s} {seconds:7.3f} s")
        imports = import_seconds(home, out)
        rest = sum(seconds for name, seconds in timings.items() if name != "thin + retime")
        print(f"  {'imports of the CLI process (median of 3)':40s} {imports:7.3f} s")
        print(f"  without the retimer the process would still take about {imports + rest:.2f} s "
              "(imports + the other stages)")
        if quick:
            return
        print_table("dictionary path against direct transfer, every CMU clip to motoman "
                    "(orientation free, --fit-workspace):",
                    [("method", "11s"), ("time scale", "10.2f"), ("max dev mm", "11.2f"),
                     ("joint step", "11.4f"), ("stops", "6d"), ("seconds", "8.2f")],
                    quality(home, Path(folder)), "failed")
        print_table("with the hand's orientation (source, --fit-workspace), every CMU clip to "
                    "motoman:",
                    [("wrist", "13s"), ("fit scale", "9.3f"), ("stops", "6d"),
                     ("duration s", "10.1f"), ("joint step", "10.3f"), ("swing mm", "9.0f")],
                    hand_orientation(home, Path(folder)), "not written")


def print_table(title: str, columns: list, rows: list, failure: str):
    """Rows ``(clip, *values)`` under ``columns`` ``[(name, format)]``; a shorter row
    ``(clip, label, error)`` is printed as ``failure: error`` after its label."""
    print("\n" + title)
    head = []
    for name, fmt in columns:
        width = int(fmt.rstrip("sdf").split(".")[0])
        head.append(f"{name:{'<' if fmt.endswith('s') else '>'}{width}s}")
    print(f"  {'clip':8s} " + " ".join(head))
    for row in rows:
        if len(row) != len(columns) + 1:
            print(f"  {row[0]:8s} {row[1]:{columns[0][1]}} {failure}: {row[2]}")
        else:
            cells = (f"{value:{fmt}}" for value, (_, fmt) in zip(row[1:], columns))
            print(f"  {row[0]:8s} " + " ".join(cells))

if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
