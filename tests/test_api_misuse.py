"""The Python API for scripts: what a script writer may plausibly pass wrong gets stx's
own errors, before any work, and stx's values cannot be changed behind its back (the
API sweep of stop 20 found each of these as a silent wrong result or a foreign
exception)."""

import os
import warnings

import numpy as np
import pytest
from dictionary_helpers import robot_path, small_dictionary

from stx.core import CartesianPath, JointTrajectory, Recording, Sim3
from stx.core.cell import Cell
from stx.core.dictionary import decode_skill, encode_path
from stx.core.dictionary.store import dictionary_dir, find_dictionary
from stx.core.errors import InputError, ValidationError
from stx.plugins.registry import load_registry
from stx.plugins.transfer import Transfer


@pytest.fixture(scope="module")
def demo():
    from stx.adapters.human.demo import builtin_demonstration

    return builtin_demonstration()


@pytest.mark.parametrize("options, message", [
    (dict(nnz=3, tol_mm=0.5), "give either nnz or tol_mm"),
    (dict(nnz=0), r"nnz \(codes per window\) must be a whole number >= 1, got 0"),
    (dict(direct="false"), "direct must be True or False, got 'false'"),
    (dict(fit_workspace="no"), "fit_workspace must be True or False"),
    (dict(speed_scale=0), r"speed_scale must be a number in \[0.01, 1\], got 0"),
    (dict(speed_scale="0.5"), "speed_scale must be a number"),
    (dict(goal=[0.3, 0.1]), r"goal must be 3 finite numbers .*, got \[0.3, 0.1\]"),
    (dict(goal="0.35,0.1,0.3"), "goal must be 3 finite numbers"),
    (dict(cell=["z>=0"]), r"cell must be a stx.core.cell.Cell \(Cell.parse"),
    (dict(speedscale=0.5), "an INFORM job takes no option speedscale"),
    (dict(tol_mm=1e4), r"tol_mm \(the coding tolerance\) must be in \(0, 1000\]"),
])
def test_bad_settings_of_run_are_refused_before_any_work(demo, tmp_path, options, message):
    store = tmp_path / "store"
    transfer = Transfer(load_registry(), store=store)
    with pytest.raises(InputError, match=message):
        transfer.run(demo, "motoman", tmp_path / "D.JBI", **options)
    assert not store.exists() and not (tmp_path / "D.JBI").exists()


def test_a_baxter_program_option_that_does_not_exist_is_refused_first(demo, tmp_path):
    transfer = Transfer(load_registry(), store=tmp_path / "store")
    with pytest.raises(InputError, match="a Baxter .csv program takes no option grip"):
        transfer.run(demo, "baxter", tmp_path / "b.csv", grip=50)


def test_a_recording_over_an_hour_made_in_a_script_is_refused_by_run(demo, tmp_path):
    """The hour limit held only for files loaded by Transfer.load (times in ms: 7492 s
    became an 11,989 s program)."""
    long = Recording("human", CartesianPath(demo.path.t * 1000.0, demo.path.positions,
                                            frame="human"))
    with pytest.raises(InputError, match="the recording: the motion lasts 7492 s; stx transfers at most 3600"):
        Transfer(load_registry(), store=tmp_path / "store").run(long, "motoman",
                                                                tmp_path / "L.JBI")
    assert not (tmp_path / "store").exists()


def test_a_recording_s_path_must_be_in_its_platform_s_frame(demo):
    with pytest.raises(ValidationError, match="a recording of platform 'motoman' has its path "
                                              "in frame 'human'"):
        Recording("motoman", demo.path)
    assert Recording("human", CartesianPath(demo.path.t, demo.path.positions)).platform == "human"


def test_coding_refuses_a_dictionary_of_another_platform(tmp_path):
    dictionary = small_dictionary()                 # motoman's
    human_path = CartesianPath(np.arange(50) / 100, np.zeros((50, 3)) + 0.1, frame="human")
    with pytest.raises(InputError, match=r"the path is in frame 'human', but dictionary "
                                         r"[0-9a-f]+ is 'motoman''s"):
        encode_path(human_path, dictionary)
    with pytest.raises(InputError, match="the platform is 'baxter'"):
        encode_path(robot_path(), dictionary, platform="baxter")


def test_a_tolerance_that_leaves_no_code_warns_that_it_is_metres():
    path = robot_path(seconds=1.0)
    with pytest.warns(UserWarning, match="the tolerance 1 m leaves no codes at all .* the "
                                         "tolerance is in metres"):
        skill = encode_path(path, small_dictionary(), tol=1.0, window=0.3)
    assert skill.nnz == 0
    with warnings.catch_warnings():
        warnings.simplefilter("error")              # 1 mm: codes, no warning
        assert encode_path(path, small_dictionary(), tol=1e-3, window=0.3).nnz > 0


def test_stx_values_cannot_be_changed_behind_its_back():
    lower = np.array([-1.0, -1.0, 0.0])
    cell = Cell(lower, np.array([1.0, 1.0, 1.0]))
    lower[2] = 0.5                                  # the caller's array, changed later
    assert cell.lower[2] == 0.0
    with pytest.raises(ValueError, match="read-only"):
        cell.upper[0] = 9.0
    dictionary = small_dictionary()
    skill = encode_path(robot_path(seconds=1.0), dictionary, tol=1e-3, window=0.3)
    for array in (skill.values, skill.support, skill.anchor, dictionary.atoms):
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 0


def test_a_store_under_home_is_one_store(tmp_path, monkeypatch):
    monkeypatch.setenv("HOME", str(tmp_path))
    transfer = Transfer(load_registry(), store="~/stx")
    assert transfer.store == tmp_path / "stx"
    assert dictionary_dir("~/stx") == tmp_path / "stx" / "dictionaries"


def test_strings_where_sequences_are_expected(tmp_path):
    with pytest.raises(ValidationError, match="joint_names must be a sequence of names, got "
                                              "'s0e'"):
        JointTrajectory(np.arange(3.0), np.zeros((3, 3)), "s0e")
    dictionary = small_dictionary()
    dictionary.save(tmp_path / "dictionary.npz")
    assert find_dictionary(dictionary.id, tmp_path / "none", also=str(tmp_path)).id == \
        dictionary.id
    assert Cell.parse("z>=0.1").lower[2] == 0.1     # one bound as a string


def test_a_sim3_holds_one_rotation():
    with pytest.raises(ValidationError, match=r"rotation must be one 3x3 matrix, got shape "
                                              r"\(2, 3, 3\)"):
        Sim3(1.0, np.stack([np.eye(3)] * 2), np.zeros(3))
    with pytest.raises(ValidationError, match="scale must be a positive finite number, got "
                                              "None"):
        Sim3(None, np.eye(3), np.zeros(3))


def test_a_clip_that_is_no_path_or_no_file_is_refused(tmp_path):
    transfer = Transfer(load_registry(), store=tmp_path)
    read, write = os.pipe()
    try:
        with pytest.raises(InputError, match="a clip is a file's path, got 3"):
            transfer.load(3)
        with pytest.raises(InputError, match=f"a clip is a file's path, got {read}"):
            transfer.load(read)
        os.fstat(read)                              # the caller's descriptor is still open
    finally:
        os.close(read)
        os.close(write)
    with pytest.raises(InputError, match="missing.amc: no such file"):
        transfer.load(tmp_path / "missing.amc")
    with pytest.raises(InputError, match="is not a file"):
        transfer.load(tmp_path)


def test_an_asf_that_is_no_file_is_refused_as_a_clip_is(tmp_path, shared_data):
    """The ASF named for a clip, or for the built-in demonstration: the same InputError
    naming it, not Python's FileNotFoundError."""
    transfer = Transfer(load_registry(), store=tmp_path)
    clip = shared_data / "cmu" / "13_17.amc"
    for args in ((clip,), ()):
        with pytest.raises(InputError) as caught:
            transfer.load(*args, asf=tmp_path / "missing.asf")
        assert str(caught.value) == f"{tmp_path / 'missing.asf'}: no such file"
        with pytest.raises(InputError, match="is not a file"):
            transfer.load(*args, asf=tmp_path)
        with pytest.raises(InputError, match="an ASF is a file's path, got 7"):
            transfer.load(*args, asf=7)


def test_a_reader_option_that_does_not_exist_is_refused_by_name(tmp_path, shared_data):
    """A misspelt option (fsp for fps) was Python's TypeError from inside the reader, or
    for a robot program silently ignored."""
    transfer = Transfer(load_registry(), store=tmp_path)
    clip = shared_data / "cmu" / "07_05.amc"
    with pytest.raises(InputError) as caught:
        transfer.load(clip, fsp=60)
    assert str(caught.value) == (f"{clip}: the amc reader takes no option 'fsp' (it takes asf, "
                                 "fps, raw, repair_glitches, cutoff)")
    kinect = shared_data / "kinect" / "msrc12" / "P1_1_6A_p19.csv"
    with pytest.raises(InputError, match=r"the msrc12 reader takes no option 'bogus', 'z'"):
        transfer.load(kinect, z=1, bogus=2)
    with pytest.raises(InputError, match=r"the path-csv reader takes no option 'raw'"):
        path = tmp_path / "p.csv"
        path.write_text("t,x,y,z\n0,0.1,0.2,0.3\n1,0.1,0.2,0.4\n")
        transfer.load(path, raw=True)
    # the options the readers take still reach them
    smoothed = transfer.load(clip, cutoff=2.0).path.positions
    assert not np.allclose(smoothed, transfer.load(clip).path.positions)
    job = tmp_path / "A.JBI"
    transfer.run(transfer.load(), "motoman", job, direct=True)     # no dictionary to learn
    with pytest.raises(InputError, match=r"A.JBI: the inform reader takes no option 'cutoff' "
                                         r"\(it takes none\)"):
        transfer.load(job, platform="motoman", cutoff=2.0)


def test_decoding_bounds_its_size_and_takes_numpy_numbers():
    dictionary = small_dictionary()
    skill = encode_path(robot_path(seconds=1.0), dictionary, tol=1e-3, window=0.3)
    with pytest.raises(InputError, match="a decoded path holds at most 8,640,000"):
        decode_skill(skill, dictionary, rate=1e9)
    slow = decode_skill(skill, dictionary, time_scale=np.float32(2.0), rate=np.int64(50))
    assert slow.duration == pytest.approx(2 * skill.duration, abs=0.02)


def test_the_options_an_inform_job_takes_are_write_jobs_own():
    import inspect

    from stx.adapters.motoman.controller import JOB_OPTIONS
    from stx.adapters.motoman.inform import write_jobs

    keywords = set(inspect.signature(write_jobs).parameters) - {"platform", "trajectory",
                                                                "destination", "name"}
    assert JOB_OPTIONS == keywords


def test_positions_are_checked_for_their_joints_and_numbers():
    limits = load_registry().platform("motoman").limits
    with pytest.raises(ValidationError, match=r"waypoint 0 has joint 'l' at nan"):
        limits.check_positions([[0.0, np.nan, 0, 0, 0, 0]])
    with pytest.raises(ValidationError, match=r"waypoints have 2 joints, the limits 6 "
                                              r"\(s, l, u, r, b, t\)"):
        limits.check_positions([[0.0, 0.0]])


def test_a_platform_is_named_by_a_string_or_a_urdf_path(shared_data):
    registry = load_registry()
    with pytest.raises(InputError, match="a platform is named by a string .*, got 42"):
        registry.platform_info(42)
    urdf = shared_data / "robots" / "motoman_mh5" / "mh5.urdf"   # a Path works as its string
    assert registry.platform_info(urdf).name == registry.platform_info(str(urdf)).name


def test_names_bare_arrays_and_empty_points_get_stx_errors(demo, tmp_path):
    from stx.core.dictionary.store import load_or_learn
    from stx.core.retiming.demonstration import retime_demonstration

    with pytest.raises(InputError, match="load_or_learn needs a platform instance"):
        load_or_learn("human", store=tmp_path)
    limits = load_registry().platform("motoman").limits
    with pytest.raises(ValidationError, match="retime_demonstration needs a JointTrajectory"):
        retime_demonstration(np.zeros((5, 6)), limits)
    cell = Cell.parse(["z>=0"])
    with pytest.raises(InputError, match=r"cell points are \(..., 3\) metres, got shape \(5, 2\)"):
        cell.outside(np.zeros((5, 2)))
    with pytest.raises(InputError, match=r"got shape \(0, 3\)"):
        cell.push(np.zeros((0, 3)))
    transfer = Transfer(load_registry(), store=tmp_path / "store")
    with pytest.raises(InputError, match="the recording is 'human''s, not 'motoman''s"):
        transfer.reproduce(demo, "motoman")      # a platform given by its name
