"""The synthesizer's body tracker against a real one (Kinect v2 skeletons with tracking states)."""

from __future__ import annotations

import numpy as np
import pytest

from foa_cli.geometry import min_jerk
from foa_cli.synth.tracker import REAL, TrackerNoise, measure, real_tracks
from tests.conftest import SHARED

KINECT_V2 = SHARED / "fixtures" / "real" / "kinect-v2-skeleton"


@pytest.mark.skipif(not KINECT_V2.is_dir(), reason=f"no real skeletons at {KINECT_V2} (the workplace's shared fixtures)")
def test_the_real_figures_are_those_the_synthesizer_is_drawn_to() -> None:
    got = measure(real_tracks(KINECT_V2))
    for name in ("still_robust", "still_std", "moving_robust", "moving_std", "inferred_share", "dropped_share"):
        assert getattr(got, name) == pytest.approx(getattr(REAL, name), rel=0.05), name
    assert got.inferred_run_mean == pytest.approx(REAL.inferred_run_mean, rel=0.05)


def _track(rng: np.random.Generator, n: int, hz: float) -> tuple[np.ndarray, np.ndarray]:
    """A hand that rests and moves in turn, in minimum-jerk movements of 0.7 to 1.2 s."""
    t = np.arange(n) / hz
    x = np.zeros((n, 3))
    p, i = np.zeros(3), 0
    while i < n:
        k = int(rng.integers(int(0.7 * hz), int(1.3 * hz)))
        x[i:i + k] = p
        i += k
        q = p + rng.normal(0, 0.3, 3)
        k = int(rng.integers(int(0.7 * hz), int(1.2 * hz)))
        x[i:i + k] = (p + (q - p) * min_jerk(np.linspace(0, 1, k))[:, None])[:max(0, min(k, n - i))]
        i, p = i + k, q
    return t, x


def test_the_synthesized_tracker_jitters_and_loses_the_hand_as_the_real_one() -> None:
    rng = np.random.default_rng(3)
    noise = TrackerNoise()
    tracks = []
    for _ in range(12):
        t, x = _track(rng, 600, 30.0)
        speed = np.linalg.norm(np.gradient(x, t, axis=0), axis=1)
        inferred = noise.inferred(rng, len(t), 30.0)
        y = x + noise.jitter(rng, speed) + noise.inferred_error(rng, inferred, 30.0)
        tracks.append((t, y, np.where(inferred, 1, 2)))
    got = measure(tracks)
    assert got.still_robust == pytest.approx(REAL.still_robust, rel=0.2)
    assert got.still_std == pytest.approx(REAL.still_std, rel=0.25)
    assert got.moving_robust == pytest.approx(REAL.moving_robust, rel=0.2)
    assert got.moving_std == pytest.approx(REAL.moving_std, rel=0.25)
    assert got.inferred_share == pytest.approx(REAL.inferred_share, abs=0.04)
    assert got.inferred_run_mean == pytest.approx(REAL.inferred_run_mean, rel=0.4)


@pytest.mark.skipif(not KINECT_V2.is_dir(), reason=f"no real skeletons at {KINECT_V2} (the workplace's shared fixtures)")
def test_the_synthesizers_withdrawals_span_the_pace_at_which_real_hands_leave_a_hold() -> None:
    """A decelerating hand's fingertip leaves the object a few cm into the withdrawal, so how fast a withdrawal
    begins sets when the release is. Real hands leaving a hold (the Kinect v2 gestures) go from 4 to 8 cm away in
    0.051 s (median); the synthesizer's withdrawals must include that pace. At the one pace drawn before
    (1.0-1.5 s), the quickest took 0.067 s of these 24."""
    from foa_cli.synth import demo
    from foa_cli.synth.tracker import departure_times

    real = float(np.median(departure_times(real_tracks(KINECT_V2))))
    assert real == pytest.approx(0.051, abs=0.005)
    tracks = []
    for scenario in ("pick-place", "open"):
        for seed in range(12):
            d = demo.build(scenario, "clean", seed)
            t = np.arange(d.release_t - d.kinematics.release_pause_s + 0.02, d.release_t + 1.6, 1 / 30)  # the hold, then away
            x = np.stack([d.hands[d.hand].at(s) for s in t])
            tracks.append((t, x, np.full(len(t), 2)))
    ours = departure_times(tracks, hold_s=0.05)
    assert len(ours) >= 0.75 * len(tracks)  # one withdrawal each, but where the hold is too short for the speed's 0.4 s fit
    assert ours.min() <= real <= ours.max()
    assert 0.5 * real <= float(np.median(ours)) <= 2 * real
