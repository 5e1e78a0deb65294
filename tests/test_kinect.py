"""Kinect v1 readers (issue 3, req. 4): layouts, handedness, body frame, normalization, time."""

import warnings

import numpy as np
import pytest

from stx.adapters.human.kinect import (JOINT, SDK_FROM_ACTION3D, parse_action3d,
                                       parse_daily_activity, parse_msrc12, parse_utkinect)
from stx.adapters.human.kinect_arm import KINECT_CUTOFF_HZ, right_side_is_labelled_right
from stx.adapters.human.platform import HumanArm
from stx.adapters.human.readers import (Action3dReader, AmcReader, DailyActivityReader,
                                        Msrc12Reader, UtKinectReader)
from stx.core import InputError

FILES = {
    "msrc12": ["msrc12/P1_1_3A_p06.csv", "msrc12/P1_1_6A_p19.csv", "msrc12/P1_1_8A_p19.csv"],
    "msr-action3d": [f"msr_action3d/{a}_s01_e01_skeleton3D.txt" for a in ("a01", "a05", "a09", "a12")],
    "msr-daily3d": ["msr_daily_activity3d/a01_s01_e01_skeleton.txt", "msr_daily_activity3d/guitar.txt"],
    "utkinect": ["utkinect/joints_s01_e01.txt"],
}
READERS = {"msrc12": Msrc12Reader, "msr-action3d": Action3dReader,
           "msr-daily3d": DailyActivityReader, "utkinect": UtKinectReader, "amc": AmcReader}
# shared/data/README.md section 2
FRAMES = {"P1_1_3A_p06.csv": 940, "P1_1_6A_p19.csv": 965, "P1_1_8A_p19.csv": 901,
          "a01_s01_e01_skeleton3D.txt": 54, "a05_s01_e01_skeleton3D.txt": 44,
          "a09_s01_e01_skeleton3D.txt": 38, "a12_s01_e01_skeleton3D.txt": 49,
          "a01_s01_e01_skeleton.txt": 129, "guitar.txt": 206}


@pytest.fixture(scope="module")
def kinect(shared_data):
    return shared_data / "kinect"


@pytest.fixture(scope="module")
def arm():
    return HumanArm()


def all_files():
    return [(fmt, f) for fmt, files in FILES.items() for f in files]


@pytest.mark.parametrize("fmt, name", all_files())
def test_each_reader_claims_its_own_files_only(kinect, fmt, name):
    path = kinect / name
    head = path.read_bytes()[:4096]
    claims = {n: cls().claims(path, head) for n, cls in READERS.items()}
    assert claims == {n: n == fmt for n in READERS}


def test_readers_do_not_claim_the_cmu_files_or_tagstreams(shared_data):
    for path in [shared_data / "cmu" / "13_17.amc", shared_data / "cmu" / "13.asf",
                 shared_data / "kinect" / "msrc12" / "P1_1_3A_p06.tagstream",
                 shared_data / "kinect" / "utkinect" / "actionLabel.txt"]:
        head = path.read_bytes()[:4096]
        claims = {n for n, cls in READERS.items() if cls().claims(path, head)}
        assert claims == ({"amc"} if path.suffix == ".amc" else set()), path


@pytest.mark.parametrize("fmt, name", all_files())
def test_recordings_are_normalized_arms_in_the_human_frame(kinect, arm, fmt, name):
    rec = READERS[fmt]().read(kinect / name)
    path = rec.path
    assert rec.platform == "human" and path.frame == "human" and rec.joints is None
    assert rec.notes["format"] == fmt and rec.notes["cutoff_hz"] == KINECT_CUTOFF_HZ
    basename = name.split("/")[1]
    if basename in FRAMES:
        assert rec.notes["frames"] == FRAMES[basename]
    marks = path.landmarks
    np.testing.assert_allclose(marks["shoulder"], np.broadcast_to(arm.shoulder_rest, marks["shoulder"].shape))
    for (a, b), length in zip([("shoulder", "elbow"), ("elbow", "wrist"), ("wrist", None)],
                              arm.segment_lengths.values()):
        end = path.positions if b is None else marks[b]
        np.testing.assert_allclose(np.linalg.norm(end - marks[a], axis=1), length, atol=1e-9)
    dt = np.diff(path.t)
    np.testing.assert_allclose(dt, 1 / 30, rtol=1e-6)
    # measured Kinect segments are adult-sized before normalization
    measured = rec.notes["measured_segment_lengths"]
    assert 0.18 < measured["upper_arm"] < 0.35 and 0.18 < measured["forearm"] < 0.35


def test_msrc12_uses_its_microsecond_stamps(kinect):
    name = kinect / "msrc12" / "P1_1_3A_p06.csv"
    stamps = np.loadtxt(name)[:, 0]
    rec = Msrc12Reader().read(name)
    # 20 leading rows have no skeleton; time runs over the remaining stamps
    assert rec.notes["first_frame"] == 20 and rec.notes["resampled"]
    assert rec.path.duration == pytest.approx((stamps[-1] - stamps[20]) * 1e-6, abs=1 / 30)
    assert not rec.notes["fps_assumed"]


def test_action3d_is_reordered_and_its_mirrored_labels_are_swapped(kinect, arm):
    path = kinect / "msr_action3d" / "a01_s01_e01_skeleton3D.txt"
    skel = parse_action3d(path.read_text(), path)
    raw = np.loadtxt(path).reshape(-1, 20, 4)
    np.testing.assert_array_equal(skel.joints[:, JOINT["HEAD"]], raw[:, 19, :3])
    np.testing.assert_array_equal(skel.joints[:, JOINT["HAND_LEFT"]], raw[:, 12, :3])
    assert sorted(SDK_FROM_ACTION3D) == list(range(20))
    assert not right_side_is_labelled_right(skel.joints)
    rec = Action3dReader().read(path)
    assert rec.notes["labels_swapped"]
    # a01 "high arm wave" with the right arm (the file's "left" hand, joint 12)
    assert rec.path.positions[:, 1].max() > arm.shoulder_rest[1] + 0.4
    for other in ("msrc12/P1_1_3A_p06.csv", "msr_daily_activity3d/a01_s01_e01_skeleton.txt"):
        assert not READERS["msrc12" if other.endswith("csv") else "msr-daily3d"]().read(
            kinect / other).notes["labels_swapped"]


def test_body_frame_axes(kinect, arm):
    # G3 "push right": the right hand pushes forward (+z), in front of the body
    push = Msrc12Reader().read(kinect / "msrc12" / "P1_1_3A_p06.csv").path.positions
    reach = sum(arm.segment_lengths.values())
    assert push[:, 2].max() > 0.8 * reach
    # G6 "shoot": both arms raised forward to shoulder height
    shoot = Msrc12Reader().read(kinect / "msrc12" / "P1_1_6A_p19.csv").path.positions
    forward = shoot[np.argmax(shoot[:, 2])]
    assert abs(forward[1] - arm.shoulder_rest[1]) < 0.25 and forward[2] > 0.7 * reach
    # the hand hangs down between gestures: lowest hand below the shoulder by most of the arm
    assert push[:, 1].min() < arm.shoulder_rest[1] - 0.8 * reach


def test_fps_option_and_frame_numbers(kinect):
    path = kinect / "msr_action3d" / "a05_s01_e01_skeleton3D.txt"
    at30 = Action3dReader().read(path)
    at15 = Action3dReader().read(path, fps=15)
    assert at30.path.duration == pytest.approx(43 / 30) and at15.path.duration == pytest.approx(43 / 15)
    assert at30.notes["fps_assumed"] and not at15.notes["fps_assumed"]
    ut = kinect / "utkinect" / "joints_s01_e01.txt"
    skel = parse_utkinect(ut.read_text(), ut)
    assert len(skel.joints) == 560 - 15 and skel.notes["repeated_ids_dropped"] == 15
    assert skel.frame_numbers[-1] == 2290 - 190
    rec = UtKinectReader().read(ut)
    assert rec.path.duration == pytest.approx(2100 / 30, abs=1 / 30) and rec.notes["resampled"]


def test_raw_option_turns_the_filter_off(kinect):
    path = kinect / "msr_daily_activity3d" / "guitar.txt"
    raw = DailyActivityReader().read(path, raw=True)
    smooth = DailyActivityReader().read(path)
    assert raw.notes["cutoff_hz"] is None and not raw.notes["filtered"]
    jitter = lambda p: np.abs(np.diff(p, 2, axis=0)).mean()
    assert jitter(smooth.path.positions) < 0.5 * jitter(raw.path.positions)


def _bad(tmp_path, text, name="bad.txt"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_bad_kinect_files_name_the_line(kinect, tmp_path):
    a01 = (kinect / "msr_action3d" / "a01_s01_e01_skeleton3D.txt").read_text().split("\n")
    with pytest.raises(InputError, match="not whole frames") as info:
        parse_action3d("\n".join(a01[:45]), "a.txt")
    assert info.value.line == 45
    broken = a01[:]
    broken[7] = "0.1 0.2 zz 1"
    with pytest.raises(InputError, match="'zz' is not a number") as info:
        parse_action3d("\n".join(broken), "a.txt")
    assert info.value.line == 8
    broken[7] = "0.1 0.2 nan 1"
    with pytest.raises(InputError, match="NaN"):
        parse_action3d("\n".join(broken), "a.txt")
    msrc = (kinect / "msrc12" / "P1_1_3A_p06.csv").read_text().split("\n")
    cut = msrc[:30] + [" ".join(msrc[30].split()[:50])]
    with pytest.raises(InputError, match="has 50 values, expected 81") as info:
        parse_msrc12("\n".join(cut), "m.csv")
    assert info.value.line == 31
    # finite but no position: refused at its line, before any statistic overflows
    far = msrc[:40]
    values = far[30].split()
    values[1 + 4 * 11] = "1e308"                             # HAND_RIGHT x of frame 31
    far[30] = " ".join(values)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match=r"HAND_RIGHT x = 1e\+308 m is no position") as info:
            parse_msrc12("\n".join(far), "m.csv")
    assert info.value.line == 31
    back = msrc[:30] + [msrc[10]]
    with pytest.raises(InputError, match="does not follow") as info:
        parse_msrc12("\n".join(back), "m.csv")
    assert info.value.line == 31
    daily = (kinect / "msr_daily_activity3d" / "a01_s01_e01_skeleton.txt").read_text().split("\n")
    with pytest.raises(InputError, match="truncated") as info:
        parse_daily_activity("\n".join(daily[:500]), "d.txt")
    with pytest.raises(InputError, match="nFrames 20"):
        parse_daily_activity("129 25\n" + "\n".join(daily[1:]), "d.txt")
    ut = (kinect / "utkinect" / "joints_s01_e01.txt").read_text().split("\n")
    with pytest.raises(InputError, match="comes after") as info:
        parse_utkinect("\n".join([ut[5], ut[2]]), "u.txt")
    assert info.value.line == 2
    with pytest.raises(InputError, match="not metres"):
        parse_action3d("\n".join(" ".join(str(float(v) * 1000) for v in line.split()[:3]) + " 1"
                                 for line in a01[:40]), "screen.txt")
    with pytest.raises(InputError, match="empty"):
        Action3dReader().read(_bad(tmp_path, "\n\n"))
