"""Unwrapping, glitch repair and zero-phase filtering (issue 3, req. 1 and 3), on real clips."""

import numpy as np
import pytest

from stx.adapters.human.amc import parse_amc
from stx.adapters.human.arm import arm_angles
from stx.adapters.human.asf import parse_asf
from stx.adapters.human.cleaning import (CUTOFF_HZ, find_glitches, lowpass, lowpass_bone_angles,
                                         repair, step_speeds, unwrap_angles)
from stx.adapters.human.cmu import filter_arm, read_amc
from stx.adapters.human.platform import HumanArm

FPS = 120.0


def load(shared_data, clip):
    skeleton = parse_asf(shared_data / "cmu" / f"{clip.split('_')[0]}.asf")
    motion = parse_amc(shared_data / "cmu" / f"{clip}.amc", skeleton)
    return HumanArm(skeleton), unwrap_angles(arm_angles(motion))


@pytest.fixture(scope="module")
def recordings(shared_data):
    return {clip: read_amc(shared_data / "cmu" / f"{clip}.amc")
            for clip in ("13_17", "14_10", "124_01", "13_29", "14_20", "07_05")}


def test_wrapped_angles_are_unwrapped(shared_data):
    skeleton = parse_asf(shared_data / "cmu" / "124.asf")
    raw = arm_angles(parse_amc(shared_data / "cmu" / "124_01.amc", skeleton))
    assert np.degrees(raw[:, 2]).max() == pytest.approx(358.6, abs=0.1)  # rhumerus rx
    assert np.degrees(raw[:, 4]).max() == pytest.approx(288.2, abs=0.1)  # rhumerus rz
    # the same motion as a writer that wraps into (-180, 180] would store it
    wrapped = (raw + np.pi) % (2 * np.pi) - np.pi
    assert np.abs(np.diff(wrapped, axis=0)).max() > 1.5 * np.pi  # 179 next to -179
    q = unwrap_angles(wrapped)
    assert np.abs(np.diff(q, axis=0)).max() < np.radians(60)
    turns = (q - raw) / (2 * np.pi)
    np.testing.assert_allclose(turns, np.round(turns[0]) + 0 * turns, atol=1e-9)


def test_known_glitches_are_found_and_repaired(recordings):
    # 13_17: frames 698-715 hold one pose, then the hand snaps 13 cm (15.5 m/s) at 716
    assert recordings["13_17"].notes["glitches_repaired"] == 1
    assert recordings["13_17"].notes["glitch_frames"] == [[698, 715]]
    # 14_10: frames 3096-3112 are displaced (hand out at 27 m/s, back at 28 m/s)
    assert recordings["14_10"].notes["glitches_repaired"] == 1
    assert recordings["14_10"].notes["glitch_frames"] == [[3096, 3112]]
    for clip in ("124_01", "13_29", "14_20", "07_05"):
        assert recordings[clip].notes["glitches_repaired"] == 0, clip


def test_the_glitch_speeds_are_implausible_and_gone_after_repair(shared_data, recordings):
    arm, q = load(shared_data, "14_10")
    t = np.arange(len(q)) / FPS
    speed = step_speeds(arm.tool_positions(q), t)
    assert speed[3094] > 20 and speed[3111] > 20     # steps 3095->3096 and 3112->3113
    after = step_speeds(recordings["14_10"].path.positions, recordings["14_10"].path.t)
    assert after.max() < 5.0
    assert step_speeds(recordings["13_17"].path.positions, recordings["13_17"].path.t).max() < 10


def test_a_fast_pitch_is_not_a_glitch(recordings):
    pitch = recordings["124_01"]
    speed = step_speeds(pitch.path.positions, pitch.path.t)
    assert speed.max() > 10.0
    assert (speed > 8.0).sum() >= 5   # sustained over many frames, not one step


def test_an_injected_spike_is_found_exactly(shared_data):
    arm, q = load(shared_data, "14_20")
    t = np.arange(len(q)) / FPS
    assert find_glitches(arm.tool_positions(q), t) == []
    spiked = q.copy()
    spiked[1000, 2:5] += np.radians([40.0, -30.0, 35.0])   # one frame of the humerus
    spiked[2000:2003, 5] += np.radians(60.0)              # three frames of the elbow
    glitches = find_glitches(arm.tool_positions(spiked), t)
    assert glitches == [(1000, 1000), (2000, 2002)]
    fixed = repair(spiked, glitches)
    np.testing.assert_allclose(fixed[1000], (q[999] + q[1001]) / 2, atol=1e-12)
    np.testing.assert_allclose(fixed[2001], q[1999] + (q[2003] - q[1999]) / 2, atol=1e-12)
    np.testing.assert_array_equal(fixed[:999], q[:999])


def test_filter_is_zero_phase_with_minus_3_db_at_the_cutoff():
    t = np.arange(2400) / FPS
    for freq, gain in ((1.0, 1.0), (CUTOFF_HZ, 2 ** -0.5), (40.0, 0.0)):
        wave = np.sin(2 * np.pi * freq * t)
        out = lowpass(wave[:, None], FPS)[:, 0]
        middle = slice(600, 1800)
        amplitude = np.sqrt(2 * np.mean(out[middle] ** 2))
        assert amplitude == pytest.approx(gain, abs=0.01), freq
        if gain > 0.5:  # no delay: correlation peaks at lag 0
            lags = [np.dot(out[middle], np.roll(wave, k)[middle]) for k in range(-3, 4)]
            assert int(np.argmax(lags)) == 3


def test_three_dof_bones_are_filtered_as_rotations(shared_data):
    """Near gimbal lock (124_01 release) filtering Euler angles one by one bends the path."""
    arm, q = load(shared_data, "124_01")
    raw_hand = arm.tool_positions(q)
    as_rotations = arm.tool_positions(filter_arm(q, FPS, CUTOFF_HZ))
    as_numbers = arm.tool_positions(lowpass(q, FPS))
    err_rot = np.linalg.norm(as_rotations - raw_hand, axis=1).max()
    err_num = np.linalg.norm(as_numbers - raw_hand, axis=1).max()
    assert err_rot < 0.04 and err_num > 0.08
    # a 3-dof bone's filtered rotation equals the element-wise filtered, re-orthonormalized matrix
    one = lowpass_bone_angles(q[:, 2:5], ("rx", "ry", "rz"), FPS)
    np.testing.assert_allclose(one, filter_arm(q, FPS, CUTOFF_HZ)[:, 2:5])


def test_recording_contents(recordings, shared_data):
    rec = recordings["13_17"]
    assert rec.platform == "human" and rec.path.frame == "human"
    assert rec.source == str(shared_data / "cmu" / "13_17.amc")
    assert len(rec.path) == 4840 and rec.path.t[1] == pytest.approx(1 / 120)
    assert rec.path.duration == pytest.approx(4839 / 120)
    assert set(rec.path.landmarks) == {"shoulder", "elbow", "wrist"}
    assert rec.joints.joint_names == HumanArm.joint_names and len(rec.joints) == 4840
    notes = rec.notes
    assert notes["format"] == "amc" and notes["fps"] == 120.0 and notes["frames"] == 4840
    assert notes["asf"].endswith("13.asf") and notes["asf_source"] == "found beside the clip"
    assert notes["filtered"] and notes["cutoff_hz"] == CUTOFF_HZ
    # the path is the arm's forward kinematics of the recorded joints
    arm = HumanArm(shared_data / "cmu" / "13.asf")
    np.testing.assert_allclose(arm.tool_positions(rec.joints.positions), rec.path.positions,
                               atol=1e-12)
    upper = np.linalg.norm(rec.path.landmarks["elbow"] - rec.path.landmarks["shoulder"], axis=1)
    np.testing.assert_allclose(upper, 0.3447, atol=1e-4)


def test_raw_skips_only_the_filter(shared_data, recordings):
    raw = read_amc(shared_data / "cmu" / "13_17.amc", raw=True)
    assert not raw.notes["filtered"] and raw.notes["glitches_repaired"] == 1
    arm, q = load(shared_data, "13_17")
    expected = repair(q, [(697, 714)])
    np.testing.assert_allclose(raw.joints.positions, expected)
    diff = np.linalg.norm(raw.path.positions - recordings["13_17"].path.positions, axis=1)
    assert 0 < np.sqrt(np.mean(diff ** 2)) < 0.005


def test_asf_fallbacks_and_fps(shared_data, tmp_path):
    clip = tmp_path / "13_17.amc"
    clip.write_bytes((shared_data / "cmu" / "13_17.amc").read_bytes()[:200000])
    text = clip.read_text()
    clip.write_text(text[: text.rindex("\n1")])  # whole frames only
    alone = read_amc(clip)
    assert alone.notes["asf_source"].startswith("none found")
    assert "built-in" in alone.notes["asf"]
    given = read_amc(clip, asf=shared_data / "cmu" / "13.asf", fps=60)
    assert given.notes["asf_source"] == "given" and given.notes["fps"] == 60.0
    assert given.path.t[1] == pytest.approx(1 / 60) and not given.notes["fps_assumed"]
    # the built-in arm is shorter than subject 13's: same angles, another arm
    reach = lambda r: np.linalg.norm(r.path.positions - r.path.landmarks["shoulder"], axis=1)
    assert reach(alone).max() < reach(given).max()


@pytest.mark.parametrize("clip, fps, cutoff", [
    (("cmu", "07_05.amc"), 20.0, 12), (("cmu", "07_05.amc"), 24.0, 12),
    (("kinect", "msr_action3d", "a01_s01_e01_skeleton3D.txt"), 8.0, 4)])
def test_a_frame_rate_too_low_to_filter_names_the_clip_and_the_way_out(shared_data, tmp_path,
                                                                     clip, fps, cutoff):
    """At fps the cut-off must be below fps / 2 (CMU 12 Hz, Kinect 4 Hz): at or above it
    the reader says so, naming the file, and --raw reads the clip unfiltered."""
    from stx.core.errors import InputError
    from stx.plugins.transfer import Transfer

    transfer = Transfer(store=tmp_path)
    path = shared_data.joinpath(*clip)
    with pytest.raises(InputError) as caught:
        transfer.load(path, fps=fps)
    assert str(caught.value) == (f"{path}: at {fps:g} Hz the low-pass filter's {cutoff} Hz "
                                 f"cut-off is not below the clip's Nyquist frequency "
                                 f"{fps / 2:g} Hz: give its true --fps, or --raw to read it "
                                 "unfiltered")
    assert transfer.load(path, fps=fps, raw=True).notes["fps"] == fps
    assert transfer.load(path, fps=2.001 * cutoff).notes["filtered"]
