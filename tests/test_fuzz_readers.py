"""Property-based fuzzing of the motion readers (issue 3, req. 7).

Small excerpts of the real files in ../shared/data are mutated (bytes deleted,
inserted or replaced, tokens swapped for junk, lines duplicated, dropped or
cut); whatever comes out, reading either succeeds or raises stx's own
InputError, never anything else.
"""

import tempfile
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from stx.adapters.human.asf import parse_asf_text
from stx.adapters.human.readers import READERS
from stx.core import InputError

JUNK = ["nan", "NaN", "inf", "-inf", "1e999", "x", "", "#", ":DEGREES", "(", ")", ",", "1", "-",
        "root", "rhumerus", "begin", "end", ":hierarchy", "\x00", "\xff", "0x10", "1.2.3", "20"]


def _lines(path: Path, count: int) -> str:
    return "".join(path.read_bytes().decode().splitlines(keepends=True)[:count])


@pytest.fixture(scope="module")
def samples(shared_data):
    cmu, kin = shared_data / "cmu", shared_data / "kinect"
    daily = (kin / "msr_daily_activity3d" / "a01_s01_e01_skeleton.txt").read_text().splitlines(True)
    return {
        "amc": (_lines(cmu / "13_17.amc", 3 + 3 * 30), "13_17.amc"),
        "msrc12": (_lines(kin / "msrc12" / "P1_1_3A_p06.csv", 26), "x.csv"),
        "msr-action3d": (_lines(kin / "msr_action3d" / "a05_s01_e01_skeleton3D.txt", 80), "x.txt"),
        "msr-daily3d": ("3 20\n" + "".join(daily[1:1 + 3 * 41]), "x.txt"),
        "utkinect": (_lines(kin / "utkinect" / "joints_s01_e01.txt", 8), "x.txt"),
        "asf": ((cmu / "13.asf").read_bytes().decode(), "13.asf"),
    }


@st.composite
def mutations(draw, text):
    """``text`` changed by one to three random edits."""
    for _ in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["delete", "insert", "token", "line", "cut", "bytes"]))
        n = len(text)
        if kind == "delete" and n:
            a = draw(st.integers(0, n - 1))
            text = text[:a] + text[a + draw(st.integers(1, 40)):]
        elif kind == "insert":
            a = draw(st.integers(0, n))
            text = text[:a] + draw(st.text(max_size=12)) + text[a:]
        elif kind == "token":
            tokens = text.split(" ")
            k = draw(st.integers(0, len(tokens) - 1))
            tokens[k] = draw(st.sampled_from(JUNK))
            text = " ".join(tokens)
        elif kind == "line":
            lines = text.split("\n")
            k = draw(st.integers(0, len(lines) - 1))
            op = draw(st.sampled_from(["dup", "drop", "swap"]))
            if op == "dup":
                lines.insert(k, lines[k])
            elif op == "drop":
                del lines[k]
            else:
                j = draw(st.integers(0, len(lines) - 1))
                lines[k], lines[j] = lines[j], lines[k]
            text = "\n".join(lines)
        elif kind == "cut":
            text = text[:draw(st.integers(0, n))]
        else:
            a = draw(st.integers(0, n))
            text = text[:a] + draw(st.binary(max_size=8)).decode("latin-1") + text[a:]
    return text


FUZZ = settings(max_examples=60, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
READER_INDEX = {cls.name: cls for cls in READERS}


@pytest.mark.parametrize("fmt", ["amc", "msrc12", "msr-action3d", "msr-daily3d", "utkinect"])
@FUZZ
@given(data=st.data())
def test_mutated_recordings_raise_only_input_errors(samples, shared_data, fmt, data):
    text, name = samples[fmt]
    mutated = data.draw(mutations(text))
    asf = shared_data / "cmu" / "13.asf" if fmt == "amc" else None
    _check_named(fmt, mutated.encode("utf-8", "surrogatepass"), name, asf)


def _check_named(fmt, data, name, asf):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / name
        path.write_bytes(data)
        reader = READER_INDEX[fmt]()
        reader.claims(path, data[:4096])
        try:
            reader.read(path, asf=asf)
        except InputError:
            pass


@FUZZ
@given(data=st.data())
def test_mutated_skeletons_raise_only_input_errors(samples, shared_data, data):
    text, _ = samples["asf"]
    mutated = data.draw(mutations(text))
    try:
        skeleton = parse_asf_text(mutated, "13.asf")
    except InputError:
        return
    # a skeleton that parses must also read (or refuse) its clip cleanly
    amc_text, _ = samples["amc"]
    with tempfile.TemporaryDirectory() as folder:
        asf = Path(folder) / "13.asf"
        asf.write_text(mutated, encoding="utf-8", errors="surrogatepass")
        clip = Path(folder) / "13_17.amc"
        clip.write_text(amc_text)
        try:
            READER_INDEX["amc"]().read(clip, asf=asf)
        except InputError:
            pass
    assert skeleton.bones
