"""foa batch: `foa run` on many recordings, on local processes or as Ray tasks.

Either way each recording is one `python -m foa_cli ... run REC -o OUT` process,
the same code path as a user's own `foa run`, so a batch's artifacts are a
local run's byte for byte. On Ray, one task per recording runs that process
on whichever node Ray places it; recordings and OUT must be paths that every
node sees. A task whose worker dies is retried by Ray (``retries`` times), then
reported; a recording that fails fails alone.
"""

from __future__ import annotations

import ctypes
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

from foa_cli.errors import UsageError


@dataclass(frozen=True)
class Outcome:
    """One recording's run: its exit status, the last line it printed, its wall time."""

    recording: Path
    code: int
    line: str
    seconds: float


PARENT_ENV = "FOA_BATCH_PARENT"  # set for a batch's `foa run`: the pid of the process that started it


def die_with_parent() -> None:
    """In a batch's `foa run`, first thing: be killed when the process that started it dies (Linux), so that a Ray
    worker killed mid-task leaves no orphan writing into OUT while its retry runs. Done here, in the new
    single-threaded process: a preexec_fn would run between fork and exec in a parent with threads (a Ray
    worker, MediaPipe), where it can deadlock."""
    parent = os.environ.pop(PARENT_ENV, None)
    if not parent:
        return
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() != int(parent):  # it died before the prctl
        os._exit(1)


@dataclass(frozen=True)
class Command:
    """What every recording's `foa run` is given: the global options (--config, --set) and run's own."""

    global_opts: tuple[str, ...] = ()
    run_opts: tuple[str, ...] = ()


def run_one(recording: str, output: str, command: Command) -> Outcome:
    """`foa GLOBAL_OPTS run RECORDING -o OUTPUT RUN_OPTS` in a process of its own."""
    t0 = time.perf_counter()
    cmd = [sys.executable, "-m", "foa_cli", *command.global_opts, "run", recording, "-o", output, *command.run_opts]
    proc = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, PARENT_ENV: str(os.getpid())})
    lines = (proc.stderr or proc.stdout).strip().splitlines()
    return Outcome(Path(recording), proc.returncode, lines[-1] if lines else "", time.perf_counter() - t0)


def _check_reachable(address: str) -> None:
    """A cluster's HOST:PORT (or ray://HOST:PORT) answers; else one line at once (Ray itself would retry a minute)."""
    if address == "auto":
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    try:
        socket.create_connection((host or "127.0.0.1", int(port)), timeout=5).close()
    except ValueError:
        raise UsageError(f"--address {address}: expected HOST:PORT (the head's GCS port, 6379 by default)") from None
    except OSError as err:
        raise UsageError(f"--address {address}: no Ray cluster answers there ({err.strerror or err}); start one "
                         "with `ray start --head`, or leave --address out for a local instance") from None


def run_local(recordings: Sequence[Path], output: Path, command: Command, jobs: int) -> list[Outcome]:
    """Each recording in a process of its own, ``jobs`` at a time, in the recordings' order."""
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        return list(pool.map(lambda rec: run_one(str(rec), str(output), command), recordings))


def run_ray(recordings: Sequence[Path], output: Path, command: Command, address: Optional[str], retries: int,
            on_done: Callable[[Outcome], None] = lambda _: None) -> list[Outcome]:
    """One Ray task (1 CPU) per recording on the cluster at ``address``, or on a local instance started for the
    batch (all this machine's CPUs, on the loopback address) when there is none."""
    try:
        import ray
        from ray.exceptions import RayError, WorkerCrashedError
    except ImportError:
        raise UsageError("--executor ray needs Ray: pip install 'foa[cluster]' (make setup installs it)") from None

    if address:
        _check_reachable(address)
    started = not ray.is_initialized()
    if started:
        opts: dict[str, Any] = {"address": address} if address else {"_node_ip_address": "127.0.0.1",
                                                                     "include_dashboard": False}
        try:
            ray.init(**opts, log_to_driver=False, configure_logging=False)
        except (ConnectionError, RuntimeError, ValueError) as e:
            raise UsageError(f"--address {address}: no Ray cluster there ({str(e).splitlines()[0]}); start one "
                             "with `ray start --head`, or leave --address out for a local instance") from None
    task = ray.remote(num_cpus=1, max_retries=retries, retry_exceptions=False)(run_one)
    try:
        refs = {task.remote(str(rec.resolve()), str(output.resolve()), command): rec for rec in recordings}
        done: dict[Path, Outcome] = {}
        pending = list(refs)
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            rec = refs[ready[0]]
            try:
                outcome: Outcome = ray.get(ready[0])
                outcome = Outcome(rec, outcome.code, outcome.line, outcome.seconds)
            except WorkerCrashedError:
                outcome = Outcome(rec, 1, f"its Ray worker died, on each of {retries + 1} tries", 0.0)
            except RayError as e:
                outcome = Outcome(rec, 1, f"Ray: {str(e).strip().splitlines()[-1]}", 0.0)
            done[rec] = outcome
            on_done(outcome)
        return [done[rec] for rec in recordings]
    finally:
        if started:
            ray.shutdown()
