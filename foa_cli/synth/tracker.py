"""What a real body tracker does to a hand: jitter, dropped frames, joints only inferred.

The figures come from real Kinect for Windows v2 skeletons
(``shared/fixtures/real/kinect-v2-skeleton/``, 30 Hz, with tracking states),
measured by :func:`measure` (``python -m foa_cli.synth.tracker DIR`` prints
them). The synthesizer's tracker (:class:`TrackerNoise`) draws from a model
with those figures, and ``tests/test_synth.py`` measures its output with the
same function and compares.

Jitter is the residual from a local quadratic fit over 0.4 s; a joint is
still below 0.1 m/s of smoothed speed and moving above 0.4 m/s. The residual
is heavy-tailed, so both its robust scale (1.4826 MAD) and its standard
deviation are reported.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from foa_cli.geometry import Array

HANDTIPS_V2 = (21, 23)  # Kinect v2 JointType: HandTipLeft, HandTipRight
STILL_MPS, MOVING_MPS = 0.1, 0.4


@dataclass(frozen=True)
class Figures:
    """A tracker's hand-tip noise (per axis, m) and its losses."""

    still_robust: float
    still_std: float
    moving_robust: float
    moving_std: float
    inferred_share: float  # of hand-tip samples
    inferred_run_mean: float  # samples
    dropped_share: float  # of frames (stamps missing from the regular rate)


def read_v2_csv(path: Path) -> tuple[Array, Array, np.ndarray]:
    """Seconds, joints (N x 25 x 3, m) and tracking states (N x 25; 0 lost, 1 inferred, 2 tracked)."""
    rows = [[float(v) for v in line.strip().split(",") if v != ""] for line in path.read_text().splitlines() if line.strip()]
    a = np.array(rows)
    joints = a[:, 1:].reshape(len(a), 25, 4)
    return (a[:, 0] - a[0, 0]) * 1e-7, joints[:, :, :3], joints[:, :, 3].astype(int)


def local_fit(t: Array, x: Array, half: float = 0.2) -> Array:
    """A local quadratic fit of ``x`` (N x 3) over +-``half`` seconds at each sample."""
    out = np.empty_like(x)
    for i in range(len(t)):
        m = np.abs(t - t[i]) <= half
        dt = t[m] - t[i]
        a = np.stack([np.ones_like(dt), dt, dt * dt], axis=1)
        coef, *_ = np.linalg.lstsq(a, x[m], rcond=None)
        out[i] = coef[0]
    return out


def _robust(r: Array) -> float:
    return float(np.median(1.4826 * np.median(np.abs(r - np.median(r, axis=0)), axis=0))) if len(r) else float("nan")


def _std(r: Array) -> float:
    return float(np.median(r.std(axis=0))) if len(r) else float("nan")


def measure(tracks: list[tuple[Array, Array, np.ndarray]]) -> Figures:
    """Figures of hand-tip tracks: each (seconds, N x 3 positions, N states)."""
    still, moving, runs = [], [], []
    inferred = total = dropped = frames = 0
    for t, x, state in tracks:
        tracked = state == 2
        smooth = local_fit(t, x)
        speed = np.linalg.norm(np.gradient(smooth, t, axis=0), axis=1)
        r = x - smooth
        still.append(r[tracked & (speed < STILL_MPS)])
        moving.append(r[tracked & (speed > MOVING_MPS)])
        inferred += int((state == 1).sum())
        total += len(state)
        edges = np.diff(np.r_[0, (state == 1).astype(int), 0])
        runs += list(np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1))
        dt = np.diff(t)
        step = float(np.median(dt))
        dropped += int(np.sum(np.round(dt / step) - 1))
        frames += int(round((t[-1] - t[0]) / step)) + 1
    s, m = np.concatenate(still), np.concatenate(moving)
    return Figures(_robust(s), _std(s), _robust(m), _std(m), inferred / max(total, 1),
                   float(np.mean(runs)) if runs else 0.0, dropped / max(frames, 1))


def departure_times(tracks: list[tuple[Array, Array, np.ndarray]], near: float = 0.04, far: float = 0.08,
                    hold_s: float = 0.25, gone: float = 0.15) -> Array:
    """How long a hand that leaves a hold takes to go from ``near`` to ``far`` (m) from where it held (s), per departure.

    A hold: at least ``hold_s`` of tracked samples slower than ``STILL_MPS`` (speed of :func:`local_fit`), where
    it held being their median; its departure, the samples after it up to ``gone`` away, all tracked. The
    times are between the samples' crossings of the two distances, interpolated. Measured this way, the pace
    at which a movement begins does not depend on when, within the tracker's jitter, it began.
    """
    out = []
    for t, x, state in tracks:
        speed = np.linalg.norm(np.gradient(local_fit(t, x), t, axis=0), axis=1)
        slow = (speed < STILL_MPS) & (state == 2)
        edges = np.diff(np.r_[0, slow.astype(int), 0])
        for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
            if t[b - 1] - t[a] < hold_s:
                continue
            d = np.linalg.norm(x[a:] - np.median(x[a:b], axis=0), axis=1)
            out_at = np.flatnonzero(d[b - a:] >= gone)
            if not len(out_at):
                continue
            end = b - a + int(out_at[0])
            if not np.all(state[a:a + end + 1] == 2):
                continue
            ts, ds = t[a:a + end + 1], d[:end + 1]
            cross = []
            for level in (near, far):
                k = int(np.flatnonzero(ds >= level)[0])
                cross.append(float(ts[k - 1] + (level - ds[k - 1]) / (ds[k] - ds[k - 1]) * (ts[k] - ts[k - 1])) if k else float(ts[0]))
            out.append(cross[1] - cross[0])
    return np.array(out)


def real_tracks(folder: Path) -> list[tuple[Array, Array, np.ndarray]]:
    """The hand-tip tracks of every Kinect v2 CSV in ``folder``."""
    out = []
    for path in sorted(folder.glob("*.csv")):
        t, joints, states = read_v2_csv(path)
        out += [(t, joints[:, j], states[:, j]) for j in HANDTIPS_V2]
    return out


# Measured on the seven real recordings (python -m foa_cli.synth.tracker shared/fixtures/real/kinect-v2-skeleton):
# still 2.5 mm robust, 4.1 mm std; moving 5.8 mm robust, 9.3 mm std (per axis); 8.2% of hand-tip samples inferred,
# in runs of 25.8 samples (0.86 s) on average; 1.3% of frames dropped, one at a time. See the README's tracker table.
REAL = Figures(0.0025, 0.0041, 0.0058, 0.0093, 0.082, 25.8, 0.013)


@dataclass(frozen=True)
class TrackerNoise:
    """A hand tracker's errors, drawn to match :data:`REAL` (rates scale with the tracker's rate).

    Jitter per axis is a scale mixture of Gaussians (a core and a heavy tail,
    as the real residuals are), its scale growing from still to moving with
    the hand's speed. Inferred runs start at random and last a geometric
    number of samples; while inferred, the joint drifts and jitters more.
    """

    core_still: float = 0.0017
    core_moving: float = 0.0042
    tail_factor: float = 5.0  # the tail's scale, in cores
    tail_share: float = 0.2
    inferred_share: float = REAL.inferred_share
    inferred_run_s: float = REAL.inferred_run_mean / 30.0
    inferred_scale: float = 0.012
    dropped_share: float = REAL.dropped_share

    def jitter(self, rng: np.random.Generator, speed: Array) -> Array:
        """Per-sample jitter (N x 3) for a hand moving at ``speed`` (m/s)."""
        w = np.clip((speed - STILL_MPS) / (MOVING_MPS - STILL_MPS), 0.0, 1.0)[:, None]
        core = self.core_still + w * (self.core_moving - self.core_still)
        tail = rng.random((len(speed), 3)) < self.tail_share
        return rng.normal(0.0, 1.0, (len(speed), 3)) * core * np.where(tail, self.tail_factor, 1.0)

    def inferred(self, rng: np.random.Generator, n: int, rate_hz: float) -> np.ndarray:
        """A mask of the samples that are only inferred: runs of mean inferred_run_s."""
        mean_run = max(self.inferred_run_s * rate_hz, 1.0)
        starts = self.inferred_share / max(mean_run * (1 - self.inferred_share), 1e-9)  # run starts per free sample
        mask = np.zeros(n, bool)
        i = 0
        while i < n:
            if rng.random() < starts:
                k = int(rng.geometric(1.0 / mean_run))
                mask[i:i + k] = True
                i += k
            i += 1
        return mask

    def inferred_error(self, rng: np.random.Generator, mask: np.ndarray, rate_hz: float) -> Array:
        """The error of inferred samples: a slow drift and more jitter (zero elsewhere)."""
        err = np.zeros((len(mask), 3))
        drift = np.zeros(3)
        alpha = np.exp(-1.0 / max(0.3 * rate_hz, 1.0))
        for i in np.flatnonzero(mask):
            drift = alpha * drift + np.sqrt(1 - alpha * alpha) * rng.normal(0.0, self.inferred_scale, 3)
            err[i] = drift + rng.normal(0.0, 0.5 * self.inferred_scale, 3)
        return err


def main(argv: list[str]) -> int:
    folder = Path(argv[1]) if len(argv) > 1 else Path(__file__).resolve().parents[2].parent / "shared/fixtures/real/kinect-v2-skeleton"
    f = measure(real_tracks(folder))
    print(f"still: {1000 * f.still_robust:.1f} mm robust, {1000 * f.still_std:.1f} mm std (per axis)")
    print(f"moving: {1000 * f.moving_robust:.1f} mm robust, {1000 * f.moving_std:.1f} mm std (per axis)")
    print(f"inferred: {100 * f.inferred_share:.1f}% of hand-tip samples, runs of {f.inferred_run_mean:.1f} samples on average")
    print(f"dropped: {100 * f.dropped_share:.2f}% of frames")
    away = departure_times(real_tracks(folder))
    print(f"leaving a hold: 4 to 8 cm away in {np.median(away):.3f} s (median of {len(away)}; {away.min():.3f}-{away.max():.3f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
