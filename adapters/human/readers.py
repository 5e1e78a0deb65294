"""Reader classes for the ``stx_readers`` hook: CMU AMC, four Kinect v1 layouts, path CSVs.

Each claims a file by its first bytes (not its name) and reads it into a
:class:`stx.core.Recording` of the ``human`` platform. Common options of
``read``: ``platform`` (a HumanArm; default from ``asf``), ``asf`` (path of
an ASF), ``fps`` (Hz), ``raw`` (no low-pass filter), ``cutoff`` (Hz),
``repair_glitches`` (default True).
"""

from __future__ import annotations

from pathlib import Path

from .text import cr_lines_to_lf, read_text

BOM = b"\xef\xbb\xbf"  # UTF-8 byte-order mark


def _head_lines(head: bytes, count: int = 25) -> list:
    """Up to ``count`` complete non-blank lines of ``head``, split into tokens."""
    if b"\x00" in head:
        return []
    if head.startswith(BOM):
        head = head[len(BOM):]
    lines = cr_lines_to_lf(head.decode("latin-1")).split("\n")
    if len(head) >= 4096 and len(lines) > 1:
        lines = lines[:-1]  # the last line may be cut
    return [line.split() for line in lines if line.strip()][:count]


def _floats(tokens) -> bool:
    try:
        [float(t) for t in tokens]
    except ValueError:
        return False
    return bool(tokens)


def _integer(token) -> bool:
    return token.lstrip("+-").isdigit()


class AmcReader:
    """Acclaim AMC motion (CMU mocap); the skeleton comes from ``asf``, the subject's ASF
    beside the clip, or the built-in generic adult."""

    name = "amc"
    platform_name = "human"
    extensions = (".amc",)

    def claims(self, path, head: bytes) -> bool:
        lines = _head_lines(head)
        for k, tokens in enumerate(lines):
            word = tokens[0].upper()
            if word in (":FULLY-SPECIFIED", ":DEGREES", ":RADIANS") or word.startswith("#!OML:ASF"):
                return True
            if word.startswith("#") or word.startswith(":"):
                continue
            return (len(tokens) == 1 and _integer(tokens[0]) and k + 1 < len(lines)
                    and lines[k + 1][0].lower() == "root")
        return False

    options = ("asf", "fps", "raw", "repair_glitches", "cutoff")

    def read(self, path, platform=None, asf=None, fps=None, raw=False, **options):
        from .cmu import read_amc

        return read_amc(path, platform=platform, asf=asf, fps=fps, raw=raw, **options)


class _KinectReader:
    """Shared ``read`` of the Kinect formats."""

    name = ""
    platform_name = "human"
    extensions = (".txt",)
    options = ("asf", "fps", "raw", "repair_glitches", "cutoff")

    def read(self, path, platform=None, asf=None, fps=None, raw=False, **options):
        from .cleaning import check_filterable
        from .cmu import check_fps
        from .kinect import PARSERS
        from .kinect_arm import KINECT_CUTOFF_HZ, KINECT_FPS, kinect_recording
        from .platform import HumanArm

        path = Path(path)
        rate = check_fps(fps, KINECT_FPS, path)
        if not raw:
            cutoff = options.get("cutoff")
            check_filterable(rate, KINECT_CUTOFF_HZ if cutoff is None else float(cutoff), path)
        skeletons = PARSERS[self.name](read_text(path), path)
        if platform is None:
            platform = HumanArm(asf)
        return kinect_recording(skeletons, platform, rate, raw=raw, fps_assumed=fps is None,
                                **options)


class Msrc12Reader(_KinectReader):
    """MSRC-12 gesture CSV: microsecond stamp + 20 joints x (x y z w) per line."""

    name = "msrc12"
    extensions = (".csv",)

    def claims(self, path, head: bytes) -> bool:
        lines = _head_lines(head, 2)
        return bool(lines) and len(lines[0]) == 81 and _integer(lines[0][0]) and _floats(lines[0])


class Action3dReader(_KinectReader):
    """MSR Action3D real-world skeletons: 20 lines of x y z c per frame (Action3D joint order)."""

    name = "msr-action3d"

    def claims(self, path, head: bytes) -> bool:
        lines = _head_lines(head, 20)
        return len(lines) >= 4 and all(len(t) == 4 and _floats(t) for t in lines)


class DailyActivityReader(_KinectReader):
    """MSR DailyActivity3D skeletons: ``nFrames 20``, then per frame a row count and rows."""

    name = "msr-daily3d"

    def claims(self, path, head: bytes) -> bool:
        lines = _head_lines(head, 3)
        return (len(lines) >= 2 and len(lines[0]) == 2 and all(_integer(t) for t in lines[0])
                and lines[0][1] == "20" and len(lines[1]) == 1 and _integer(lines[1][0]))


class UtKinectReader(_KinectReader):
    """UTKinect-Action3D joints: frame id + 20 joints x (x y z) per line."""

    name = "utkinect"

    def claims(self, path, head: bytes) -> bool:
        lines = _head_lines(head, 2)
        return bool(lines) and len(lines[0]) == 61 and _integer(lines[0][0]) and _floats(lines[0])


class PathCsvReader:
    """A hand path CSV (header ``t,x,y,z``: seconds, and metres in the human frame; what
    ``stx export`` writes). No orientations. The arm it is registered as is
    ``platform``, else the one of ``asf``, else the built-in adult: the path
    alone does not say whose arm it was."""

    name = "path-csv"
    platform_name = "human"
    extensions = (".csv",)
    options = ("asf", "fps")      # fps is refused with a reason: the file has its stamps

    def claims(self, path, head: bytes) -> bool:
        from stx.core.dictionary.pathcsv import looks_like_path_csv

        return looks_like_path_csv(head)

    def read(self, path, platform=None, asf=None, fps=None, raw=False, **options):
        from stx.core.dictionary.pathcsv import read_path_csv
        from stx.core.errors import InputError
        from stx.core.recording import Recording

        from .platform import HumanArm

        if fps is not None:
            raise InputError("a path CSV has its own time stamps: --fps does not apply",
                             source=path)
        if platform is None:
            platform = HumanArm(asf)
        hand = read_path_csv(path, frame=platform.name)
        return Recording(platform.name, hand, None, str(Path(path)),
                         {"format": self.name, "platform_parameters": dict(platform.parameters)})


READERS = [AmcReader, Msrc12Reader, Action3dReader, DailyActivityReader, UtKinectReader,
           PathCsvReader]
