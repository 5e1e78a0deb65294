"""Motion-capture and Kinect text files saved by other tools: a UTF-8 byte-order mark, or
CR alone at line ends (old Mac files), read the same as the original (real data)."""

import numpy as np
import pytest

from stx.core import InputError
from stx.plugins.registry import load_registry


def _variants(data: bytes) -> dict:
    lf = data.replace(b"\r\n", b"\n")
    return {"bom": b"\xef\xbb\xbf" + data, "cr": lf.replace(b"\n", b"\r"),
            "bom+cr": b"\xef\xbb\xbf" + lf.replace(b"\n", b"\r")}


def _read(path, **options):
    return load_registry().reader_for(path, platform_name="human").read(path, **options)


@pytest.mark.parametrize("variant", ["bom", "cr", "bom+cr"])
def test_amc_and_asf_with_a_bom_or_cr_line_ends_read_as_the_original(shared_data, tmp_path,
                                                                    variant):
    cmu = shared_data / "cmu"
    original = _read(cmu / "07_05.amc", asf=cmu / "07.asf")
    amc, asf = tmp_path / "07_05.amc", tmp_path / "07.asf"
    amc.write_bytes(_variants((cmu / "07_05.amc").read_bytes())[variant])
    asf.write_bytes(_variants((cmu / "07.asf").read_bytes())[variant])
    copy = _read(amc, asf=asf)
    assert len(copy.path) == len(original.path) == 517
    np.testing.assert_array_equal(copy.path.positions, original.path.positions)


@pytest.mark.parametrize("variant", ["bom", "cr"])
def test_a_kinect_file_with_a_bom_or_cr_line_ends_reads_as_the_original(shared_data, tmp_path,
                                                                      variant):
    source = shared_data / "kinect" / "msr_action3d" / "a01_s01_e01_skeleton3D.txt"
    original = _read(source)
    copy_path = tmp_path / source.name
    copy_path.write_bytes(_variants(source.read_bytes())[variant])
    copy = _read(copy_path)
    np.testing.assert_array_equal(copy.path.positions, original.path.positions)


def test_a_cr_only_file_names_the_line_of_a_bad_value(shared_data, tmp_path):
    """Line numbers count CR line ends as lines: the error names the line a viewer shows."""
    cmu = shared_data / "cmu"
    lines = (cmu / "07_05.amc").read_bytes().replace(b"\r\n", b"\n").split(b"\n")
    k = next(i for i, line in enumerate(lines) if line.startswith(b"rradius"))
    lines[k] = b"rradius abc"
    amc = tmp_path / "07_05.amc"
    amc.write_bytes(b"\r".join(lines))
    with pytest.raises(InputError, match="'abc' is not a number") as info:
        _read(amc, asf=cmu / "07.asf")
    assert info.value.line == k + 1
