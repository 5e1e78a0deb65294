"""--upload ftp://HOST/PATH: jobs stored on a local FTP server (pyftpdlib on 127.0.0.1)."""

import threading

import numpy as np
import pytest

from stx.adapters.motoman import MotomanHP3JC
from stx.adapters.motoman.inform import write_jobs
from stx.adapters.motoman.upload import UploadError, parse_ftp_url, upload_jobs
from stx.core import InputError, JointTrajectory


@pytest.fixture
def ftp_server(tmp_path):
    """A real FTP server in a thread; yields (port, its JOB folder)."""
    from pyftpdlib.authorizers import DummyAuthorizer
    from pyftpdlib.handlers import FTPHandler
    from pyftpdlib.servers import FTPServer

    root = tmp_path / "controller"
    (root / "JOB").mkdir(parents=True)
    authorizer = DummyAuthorizer()
    authorizer.add_user("rcmaster", "9999", str(root), perm="elradfmw")
    authorizer.add_user("ftp", "", str(root), perm="elradfmw")      # the DX default login
    handler = type("Handler", (FTPHandler,), {"authorizer": authorizer, "auth_failed_timeout": 0.05})
    server = FTPServer(("127.0.0.1", 0), handler)
    stop = threading.Event()

    def loop():
        while not stop.is_set():
            server.serve_forever(timeout=0.05, blocking=False, handle_exit=False)
        server.close_all()

    thread = threading.Thread(target=loop, daemon=True)
    thread.start()
    yield server.socket.getsockname()[1], root / "JOB"
    stop.set()
    thread.join(5)


def jobs(tmp_path, max_points=999):
    robot = MotomanHP3JC()
    t = np.linspace(0, 2, 21)
    q = np.zeros((21, 6))
    q[:, 0] = 0.5 * np.sin(t)
    q[:, 1] = 0.3 * t
    return write_jobs(robot, JointTrajectory(t, q, robot.joint_names), tmp_path / "out" / "UP.JBI",
                      max_points=max_points, tolerance=1e-9)


def test_jobs_arrive_line_for_line(tmp_path, ftp_server):
    port, folder = ftp_server
    files = jobs(tmp_path, max_points=8)
    assert len(files) > 2                         # main job plus parts
    (folder / files[0].name).write_text("an older job\n")
    stored = upload_jobs(files, f"ftp://rcmaster:9999@127.0.0.1:{port}/JOB")
    assert stored == [f.name for f in files]
    for f in files:
        # ASCII transfer: same lines; the server stores its own line ends
        assert (folder / f.name).read_text().splitlines() == f.read_text().splitlines()


def test_the_ftp_user_is_the_default_login(tmp_path, ftp_server):
    port, folder = ftp_server
    files = jobs(tmp_path)
    upload_jobs(files, f"ftp://127.0.0.1:{port}/JOB")
    assert (folder / "UP.JBI").is_file()


def test_refusals_are_upload_errors(tmp_path, ftp_server):
    port, _ = ftp_server
    files = jobs(tmp_path)
    with pytest.raises(UploadError, match="failed"):
        upload_jobs(files, f"ftp://rcmaster:wrong@127.0.0.1:{port}/JOB")
    with pytest.raises(UploadError, match="failed"):
        upload_jobs(files, f"ftp://127.0.0.1:{port}/NO_SUCH_FOLDER")


def test_urls_and_files_are_checked():
    assert parse_ftp_url("ftp://u:p%40ss@robot.local:2121/JOB") == {
        "host": "robot.local", "port": 2121, "user": "u", "password": "p@ss", "folder": "JOB"}
    assert parse_ftp_url("ftp://10.0.0.2/")["user"] == "ftp"
    with pytest.raises(InputError, match="not an ftp://"):
        parse_ftp_url("http://10.0.0.2/JOB")
    with pytest.raises(InputError, match="no such job file"):
        upload_jobs(["/nonexistent/X.JBI"], "ftp://127.0.0.1/JOB")


def test_transfer_uploads_the_jobs_it_wrote(tmp_path, ftp_server):
    """stx transfer ... --upload: the job on the controller is the one written and verified."""
    import json

    from clihelpers import run

    port, folder = ftp_server
    out = tmp_path / "DEMO.JBI"
    result = run("transfer", "--from", "human", "--to", "motoman", "-o", out, "--trajectories",
                 "1000", "--upload", f"ftp://127.0.0.1:{port}/JOB", "--json",
                 env={"STX_HOME": str(tmp_path / "home")})
    assert result.exit_code == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["uploaded"] == ["DEMO.JBI"]
    assert (folder / "DEMO.JBI").read_text().splitlines() == out.read_text().splitlines()
    # a server that refuses the login: the error says the program is written, and where
    home = {"STX_HOME": str(tmp_path / "home")}
    result = run("transfer", "--from", "human", "--to", "motoman", "-o", tmp_path / "B.JBI",
                 "--trajectories", "1000", "--upload", f"ftp://nobody:wrong@127.0.0.1:{port}/JOB",
                 env=home)
    assert result.exit_code == 1
    assert result.stderr.strip().splitlines()[-1].endswith(
        f"; the program is written ({tmp_path / 'B.JBI'}), not sent")
    assert (tmp_path / "B.JBI").exists()
