"""stx transfer with several clips: a program each, in its own folder, names unique."""

import json
import shutil

import pytest

from clihelpers import run
from test_upload import ftp_server  # noqa: F401 - the local FTP server fixture

LEARN = ["--trajectories", "1000"]


@pytest.fixture(scope="module")
def home(tmp_path_factory):
    return tmp_path_factory.mktemp("stx_home")


@pytest.fixture(scope="module")
def clips(shared_data):
    folder = shared_data / "kinect" / "msr_action3d"
    return [folder / "a01_s01_e01_skeleton3D.txt", folder / "a05_s01_e01_skeleton3D.txt"]


def test_each_clip_becomes_a_verified_program_and_a_bad_one_does_not_stop_the_batch(
        home, clips, tmp_path):
    bad = tmp_path / "notes.txt"
    bad.write_text("not a recording\n")
    out = tmp_path / "jobs"
    result = run("transfer", clips[0], bad, clips[1], "--to", "motoman", "--fit-workspace",
                 *LEARN, "-o", out, "--json", env={"STX_HOME": str(home)})
    assert result.exit_code == 2, result.stderr  # the bad file's input error
    data = json.loads(result.stdout)
    assert [r["source"] for r in data["transfers"]] == [str(c) for c in clips]
    assert len(data["failed"]) == 1 and data["failed"][0]["source"] == str(bad)
    assert "recognizes this file's content" in data["failed"][0]["error"]
    assert "[1/3]" in result.stderr and "[3/3]" in result.stderr  # progress, clip by clip
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*")) == [
        "a01_s01_e01_skeleton3D", "a01_s01_e01_skeleton3D/A01_S01_.JBI",
        "a05_s01_e01_skeleton3D", "a05_s01_e01_skeleton3D/A05_S01_.JBI"]
    for report in data["transfers"]:
        (job,) = report["outputs"]
        verified = run("verify", job, "--to", "motoman", "--json")
        assert verified.exit_code == 0 and json.loads(verified.stdout)["ok"]


def test_two_clips_that_would_share_a_program_name_are_refused_before_the_work(clips, tmp_path):
    # 'a01_s01_e01_skeleton3D' and 'a01_s01_e02_copy' are both job A01_S01_
    copy = tmp_path / "a01_s01_e02_copy.txt"
    shutil.copy(clips[0], copy)
    result = run("transfer", clips[0], copy, "--to", "motoman", "-o", tmp_path / "jobs")
    assert result.exit_code == 2
    assert "would both write program A01_S01_.JBI" in result.stderr
    assert not (tmp_path / "jobs").exists()
    other = tmp_path / "other"
    other.mkdir()
    shutil.copy(clips[0], other / clips[0].name)
    same = run("transfer", clips[0], other / clips[0].name, "--to", "motoman")
    assert same.exit_code == 2 and "would both write folder" in same.stderr


def test_a_file_for_the_folder_and_plot_are_usage_errors(clips, tmp_path):
    assert "-o is a folder" in run("transfer", *clips, "--to", "motoman", "-o",
                                   tmp_path / "X.JBI").stderr
    assert "--plot draws one transfer" in run("transfer", *clips, "--to", "motoman", "--plot",
                                              tmp_path / "p.png").stderr
    (tmp_path / "jobs").write_text("a file, not a folder\n")
    taken = run("transfer", *clips, "--to", "motoman", "-o", tmp_path / "jobs")
    assert taken.exit_code == 2 and "-o is a folder, not" in taken.stderr


def test_a_program_named_like_an_earlier_clip_s_is_removed(tmp_path):
    from stx.cli.commands._transfer_batch import _claim_names
    from stx.core.errors import InputError

    names = {}
    first = [tmp_path / "a" / "BOX.JBI", tmp_path / "a" / "BOX_1.JBI"]
    later = [tmp_path / "b" / "BOX_1.JBI", tmp_path / "b" / "BOX_1_1.JBI"]
    for path in first + later:
        path.parent.mkdir(exist_ok=True)
        path.write_text("/JOB\r\n")
    _claim_names(first, "box.amc", names)
    with pytest.raises(InputError, match="its program BOX_1.JBI has the name of one written "
                                         "for box.amc"):
        _claim_names(later, "box_1.amc", names)
    assert all(p.exists() for p in first) and not any(p.exists() for p in later)
    assert (tmp_path / "b").is_dir()    # not made by the batch: kept, though empty now
    c = [tmp_path / "c" / "BOX.JBI"]
    c[0].parent.mkdir()
    c[0].write_text("/JOB\r\n")
    with pytest.raises(InputError):
        _claim_names(c, "box_2.amc", names, made_folder=True)
    assert not (tmp_path / "c").exists()  # made by the batch for the clip: removed


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_batch_uploads_every_clip_s_program(home, clips, tmp_path, ftp_server, jobs):
    """With --jobs 2 the second clip is a worker's, its program uploaded by the batch."""
    port, folder = ftp_server
    result = run("transfer", *clips, "--to", "motoman", "--fit-workspace", *LEARN, "-o",
                 tmp_path / "jobs", "--upload", f"ftp://rcmaster:9999@127.0.0.1:{port}/JOB",
                 "--json", "--jobs", jobs, env={"STX_HOME": str(home)})
    assert result.exit_code == 0, result.stderr
    data = json.loads(result.stdout)
    assert [r["uploaded"] for r in data["transfers"]] == [["A01_S01_.JBI"], ["A05_S01_.JBI"]]
    for report in data["transfers"]:
        (job,) = report["outputs"]
        arrived = (folder / job.split("/")[-1]).read_text().splitlines()
        assert arrived == open(job, newline="").read().splitlines()


def _job_text(path):
    """A job's lines but its ///DATE (the minute it was written)."""
    return [line for line in open(path, newline="").read().split("\r\n")
            if not line.startswith("///DATE")]


def test_jobs_give_the_same_programs_reports_and_warnings_in_the_clips_order(
        home, shared_data, tmp_path):
    """--jobs 2: the store filled in the process from the first clip, every clip in two
    workers; the outcome is the batch without --jobs, clip by clip: programs, reports, a
    worker's warning and a failed clip, all in the clips' order, for a target with
    parameters."""
    from stx.adapters.human.demo import builtin_demonstration
    from stx.core.dictionary import read_skill, write_skill
    from stx.core.dictionary.pathcsv import write_path_csv
    import dataclasses

    env = {"STX_HOME": str(home)}
    demo = write_path_csv(builtin_demonstration().path, tmp_path / "wipe.csv")
    shutil.copy(demo, tmp_path / "wash.csv")
    skill = tmp_path / "arm.stx"
    assert run("encode", demo, "--from", "human", "--asf", shared_data / "cmu" / "13.asf",
               "-o", skill, *LEARN, env=env).exit_code == 0
    # a skill measured on an ASF this machine does not have: warned about, default arm
    moved = write_skill(dataclasses.replace(read_skill(skill),
                                            platform_parameters={"asf": "/no/such.asf"}),
                        tmp_path / "moved.stx")
    bad = tmp_path / "notes.txt"
    bad.write_text("not a recording\n")
    clips = [demo, moved, bad, tmp_path / "wash.csv"]
    outcomes = {}
    for jobs in (1, 2):
        out = tmp_path / f"jobs{jobs}"
        # a parametrized target: the workers make it again from its name and parameters
        result = run("transfer", *clips, "--to", "motoman", "--to-param", "tool_length=0.12",
                     "--orientation", "free", *LEARN, "-o", out, "--json", "--jobs", jobs,
                     env=env)
        assert result.exit_code == 2, result.stderr  # the bad file's input error
        outcomes[jobs] = (out, json.loads(result.stdout), result.stderr)
    (_, data1, err1), (out2, data2, err2) = outcomes[1], outcomes[2]
    assert [r["source"] for r in data2["transfers"]] == [str(demo), str(moved),
                                                         str(tmp_path / "wash.csv")]
    assert [f["source"] for f in data2["failed"]] == [str(bad)]
    assert data2["failed"] == data1["failed"]
    assert "transferring 4 clips, up to 2 at a time" in err2
    for err in (err1, err2):
        lines = [line for line in err.splitlines()
                 if line.startswith(("[", "Warning:", "Error:"))]
        assert [line.split(" ")[0] for line in lines] == [
            "[1/4]", "[2/4]", "Warning:", "[3/4]", "Error:", "[4/4]"], err
        assert "moved.stx: the skill was measured on human with asf=/no/such.asf" in lines[2]
    for first, second in zip(data1["transfers"], data2["transfers"]):
        # the same but where the files are, and whether a registration was computed first
        assert {k: v for k, v in first.items() if k not in ("outputs", "chain")} == \
            {k: v for k, v in second.items() if k not in ("outputs", "chain")}
        (job1,), (job2,) = first["outputs"], second["outputs"]
        assert job2.startswith(str(out2))
        assert _job_text(job1) == _job_text(job2) and len(_job_text(job1)) > 100
    # and the parameter was applied: the default tool makes another program
    plain = run("transfer", demo, "--to", "motoman", "--orientation", "free", *LEARN, "-o",
                tmp_path / "PLAIN.JBI", env=env)
    assert plain.exit_code == 0, plain.stderr
    (parametrized,) = data2["transfers"][0]["outputs"]
    assert _job_text(tmp_path / "PLAIN.JBI")[2:] != _job_text(parametrized)[2:]  # but names
