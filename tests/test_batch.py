"""foa batch --executor ray on a local Ray instance: the same artifacts as local processes, a bad recording failing
alone, and a task whose worker is killed retried by Ray, then reported when it dies every time."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.conftest import SAMPLES

pytest.importorskip("ray", reason="Ray is the cluster extra (pip install 'foa[cluster]'; make setup installs it)")

RECORDINGS = ("open-temporal.mcap", "pick-place-spatial.mcap")


def _data(tmp_path: Path, names: tuple[str, ...] = RECORDINGS, broken: bool = False) -> Path:
    data = tmp_path / "data"
    data.mkdir()
    for name in names:
        shutil.copy(SAMPLES / name, data / name)
    if broken:
        (data / "broken.mcap").write_bytes(b"not an mcap file")
    return data


def _batch(data: Path, out: Path, *opts: str) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, "-m", "foa_cli", "batch", str(data), "-o", str(out), *opts],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env={**os.environ, "COLUMNS": "300"})


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def _workers_running_a_recording() -> list[int]:
    """PIDs of Ray workers running a batch task: Ray titles a worker's process after the task it runs."""
    pids = []
    for entry in os.listdir("/proc"):
        try:
            if entry.isdigit() and Path(f"/proc/{entry}/cmdline").read_bytes().startswith(b"ray::run_one"):
                pids.append(int(entry))
        except OSError:
            continue
    return pids


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False


def _children(pid: int) -> list[int]:
    try:
        return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


def _runs_under(pid: int, data: Path) -> bool:
    """Whether a child of ``pid`` is a `foa run` of a recording under ``data`` (this test's own, not another
    test run's on the same machine)."""
    for child in _children(pid):
        try:
            if str(data).encode() in Path(f"/proc/{child}/cmdline").read_bytes():
                return True
        except OSError:
            continue
    return False


def _kill_the_first_worker(proc: subprocess.Popen[str], data: Path, timeout: float = 120.0) -> int:
    """SIGKILL the first Ray worker seen running a recording under ``data``, once its `foa run` has started; that
    `foa run` must die with it (no orphan writing into OUT while the retry runs)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and proc.poll() is None:
        pids = [p for p in _workers_running_a_recording() if _runs_under(p, data)]
        if pids:
            runs = _children(pids[0])
            time.sleep(0.5)  # past its start-up, into the stages
            os.kill(pids[0], signal.SIGKILL)
            end = time.monotonic() + 1.5  # (a foa run of the sample takes several seconds more)
            while time.monotonic() < end and any(_alive(c) for c in runs):
                time.sleep(0.05)
            assert not any(_alive(c) for c in runs), "the killed worker's foa run lives on"
            return pids[0]
        time.sleep(0.05)
    raise AssertionError("no Ray worker ever ran a recording")


def test_ray_gives_the_local_artifacts_and_a_bad_recording_fails_alone(tmp_path: Path) -> None:
    data = _data(tmp_path, broken=True)
    local, remote = _batch(data, tmp_path / "local", "--jobs", "2"), None
    lout, lerr = local.communicate(timeout=600)
    remote = _batch(data, tmp_path / "ray", "--executor", "ray")
    rout, rerr = remote.communicate(timeout=600)
    assert local.returncode == 1 and remote.returncode == 1, (lerr, rerr)
    assert "2 of 3 ok" in rout and "ray, local instance" in rout
    broken = [line for line in rout.splitlines() if "broken.mcap" in line]
    assert len(broken) == 1 and "│ 3 " in broken[0] and "not an MCAP" in " ".join(rout.split()), rout
    assert _files(tmp_path / "ray") == _files(tmp_path / "local")
    assert {p.name for p in (tmp_path / "ray").iterdir()} == {Path(n).stem for n in RECORDINGS}


def _ray_batch_with_a_worker_killed(tmp_path: Path, retries: int) -> tuple[Path, int, str]:
    """A Ray batch of one recording whose first worker is killed mid-task: the data, exit status and output."""
    data = _data(tmp_path, RECORDINGS[:1])
    proc = _batch(data, tmp_path / "ray", "--executor", "ray", "--retries", str(retries))
    _kill_the_first_worker(proc, data)
    out, err = proc.communicate(timeout=600)
    return data, proc.returncode, out + err


def test_a_killed_workers_task_is_retried(tmp_path: Path) -> None:
    data, code, out = _ray_batch_with_a_worker_killed(tmp_path, retries=2)
    assert code == 0 and "1 of 1 ok" in out, out
    _batch(data, tmp_path / "local").communicate(timeout=600)
    assert _files(tmp_path / "ray") == _files(tmp_path / "local")


def test_a_task_whose_worker_dies_every_time_is_reported(tmp_path: Path) -> None:
    _, code, out = _ray_batch_with_a_worker_killed(tmp_path, retries=0)
    assert code == 1 and "0 of 1 ok" in out and "Ray worker died, on each of 1 tries" in out, out


def test_an_address_where_no_cluster_answers_gets_one_line_at_once(tmp_path: Path) -> None:
    proc = _batch(_data(tmp_path, RECORDINGS[:1]), tmp_path / "out", "--executor", "ray", "--address", "127.0.0.1:1")
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 2 and err.count("\n") == 1 and "--address 127.0.0.1:1: no Ray cluster answers there" in err, err
    assert not (tmp_path / "out").exists()
