"""The grasp-release detector and the encoder on constructed data: Eq. 1 and the existence rule."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from foa_cli.config import Config
from foa_cli.stages.detect.events import Candidate, candidates, choose, smooth_existence
from foa_cli.stages.detect.locations import Locations
from foa_cli.stages.encode.templates import fit_circle, waypoints

S = 1_000_000_000


def _hand_path(stamps: np.ndarray, events: list[tuple[float, np.ndarray]]) -> np.ndarray:
    """Piecewise-linear hand path through (time s, position) keys."""
    t = stamps / S
    keys_t = np.array([k for k, _ in events])
    keys_p = np.array([p for _, p in events])
    return np.stack([np.interp(t, keys_t, keys_p[:, i]) for i in range(3)], axis=1)


def _scene(grasp_s: float = 3.0, release_s: float = 6.0, b: tuple[float, float, float] = (1.0, 0.5, 0.8),
           back: tuple[tuple[float, tuple[float, float, float]], ...] = (), held_s: float = 0.4,
           lift: tuple[tuple[float, tuple[float, float, float]], ...] = ()) -> tuple[Locations, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """A cup at A until ``held_s`` after the grasp, carried, at B after the release; seen every frame at 5 Hz.
    ``lift`` and ``back``: keys of the right hand's way after the hold at A and back to rest after the release
    (time s, position)."""
    a, b = np.array([1.0, 0.0, 0.8]), np.array(b)
    frames = np.arange(0, 10 * S, S // 5)
    stamps, voxels, cents = [], [], []
    for f in frames:
        t = f / S
        if t < grasp_s + held_s:
            pos = a
        elif t > release_s - 0.4:
            pos = b
        else:
            continue  # carried: not detected in any voxel
        stamps.append(f)
        voxels.append(np.floor(pos / 0.15))
        cents.append(pos)
    loc = Locations(np.array(stamps), np.full(len(stamps), 0.04), np.arange(len(stamps)),
                    np.array(voxels, dtype=np.int64), np.array(cents))
    hand_t = np.arange(0, 10 * S, S // 15)
    rest = np.array([1.4, 0.2, 0.9])
    right = _hand_path(hand_t, [(0, rest), (grasp_s - 1, rest), (grasp_s, a + [0.04, 0, 0]), (grasp_s + 0.4, a + [0.04, 0, 0]),
                                *[(k, np.array(p)) for k, p in lift],
                                (release_s - 0.4, b + [0.04, 0, 0]), (release_s, b + [0.04, 0, 0]),
                                *[(k, np.array(p)) for k, p in back], (release_s + 1.5 if back else release_s + 1, rest), (10, rest)])
    left = np.tile(np.array([1.4, -0.4, 0.9]), (len(hand_t), 1))
    return loc, frames, hand_t, {"left": left, "right": right}


def test_grasp_and_release_are_found_where_contact_begins_and_ends(cfg: Config) -> None:
    loc, frames, hand_t, hands = _scene()
    result = choose(candidates(loc, frames, hand_t, hands, cfg.detect, cfg.select.shape), cfg.detect)
    assert result.grasp is not None and result.release is not None
    assert result.grasp.hand == "right" and result.release.hand == "right"
    assert result.grasp.event_ns / S == pytest.approx(3.0, abs=0.1)
    assert result.release.event_ns / S == pytest.approx(6.0, abs=0.1)
    assert result.grasp.p_before >= 0.5 > result.grasp.p_after
    assert result.release.p_before < 0.5 <= result.release.p_after


def test_frames_that_missed_the_target_are_not_its_absence(cfg: Config) -> None:
    """A detector that finds the cup in only two frames of five before the grasp (and hides nothing after): a
    frame that saw the target nowhere says nothing of where it is, so the cup still was at A before the grasp."""
    loc, frames, hand_t, hands = _scene()
    kept = np.flatnonzero((loc.det_stamp_ns >= 3 * S) | (np.arange(len(loc.det_stamp_ns)) % 5 < 2))
    sparse = Locations(loc.det_stamp_ns[kept], loc.det_extent[kept], np.arange(len(kept)), loc.obs_voxel[kept],
                       loc.obs_centroid[kept])
    result = choose(candidates(sparse, frames, hand_t, hands, cfg.detect, cfg.select.shape), cfg.detect)
    assert cfg.detect.existence_frames == "detected"
    assert result.grasp is not None and result.grasp.event_ns / S == pytest.approx(3.0, abs=0.1)
    assert result.grasp.p_before >= 0.9
    # Counted as absences, the missed frames put the cup's existence at A below the threshold: no grasp.
    every = dataclasses.replace(cfg.detect, existence_frames="all")
    assert choose(candidates(sparse, frames, hand_t, hands, every, cfg.select.shape), every).grasp is None


def test_a_target_hidden_where_no_hand_is_near_is_still_there(cfg: Config) -> None:
    """After the release the cup at B is seen until 7.5 s, then no more (another object set down before it, the
    demonstrator standing in front), while both hands are half a metre away: it vanished unseen, not carried
    off, and the frames after its last sighting say nothing of where it is. Counted as its absence, they put its
    existence at B after the release below the threshold, and the release is lost."""
    loc, frames, hand_t, hands = _scene()
    kept = np.flatnonzero(loc.det_stamp_ns < 7.5 * S)
    hidden = Locations(loc.det_stamp_ns[kept], loc.det_extent[kept], np.arange(len(kept)), loc.obs_voxel[kept],
                       loc.obs_centroid[kept])
    assert cfg.detect.hidden_hand_s > 0
    result = choose(candidates(hidden, frames, hand_t, hands, cfg.detect, cfg.select.shape), cfg.detect)
    assert result.release is not None and result.release.event_ns / S == pytest.approx(6.0, abs=0.1)
    assert result.release.p_after >= 0.9
    never = dataclasses.replace(cfg.detect, hidden_hand_s=0.0)
    assert choose(candidates(hidden, frames, hand_t, hands, never, cfg.select.shape), never).release is None
    # Carried out of view (the hand at the cup when it was last seen), it is not there after its last sighting.
    carried = dict(hands, right=np.where((hand_t / S >= 7.0)[:, None], np.array([1.0, 0.55, 0.8]), hands["right"]))
    assert choose(candidates(hidden, frames, hand_t, carried, cfg.detect, cfg.select.shape), cfg.detect).release is None


def test_a_cup_moved_within_its_voxel_is_grasped_and_released_at_its_places(cfg: Config) -> None:
    """The cup is lifted and set down 9 cm nearer the camera, within the one voxel it stood in: that voxel's existence never
    changes (the cup is in it before and after, and seen nowhere while carried), so no voxel has the grasp or the
    release. Its places, where its centre stood, do."""
    loc, frames, hand_t, hands = _scene(b=(0.91, 0.0, 0.8), lift=((4.0, (0.95, 0.0, 1.0)), (5.0, (0.95, 0.0, 1.0))),
                                        back=((7.0, (0.95, 0.0, 1.0)),))
    assert len(np.unique(loc.obs_voxel, axis=0)) == 1
    assert cfg.detect.places
    on = dataclasses.replace(cfg.detect, places=True)
    result = choose(candidates(loc, frames, hand_t, hands, on, cfg.select.shape), on)
    assert result.grasp is not None and result.release is not None
    assert result.grasp.where == "place" and result.release.where == "place"
    # Within 0.15 s: the hand's piecewise-linear path here is no reach a minimum-jerk fit models (the timing's own tests).
    assert result.grasp.event_ns / S == pytest.approx(3.0, abs=0.15)
    assert result.release.event_ns / S == pytest.approx(6.0, abs=0.15)
    off = dataclasses.replace(cfg.detect, places=False)
    result = choose(candidates(loc, frames, hand_t, hands, off, cfg.select.shape), off)
    assert result.grasp is None and result.release is None


def test_a_grasp_whose_hand_never_left_the_distance_limit_before_a_closer_pass_is_still_a_candidate(cfg: Config) -> None:
    """In a sequence the cup is set down 16 cm from where it stood, so the hand stays within Eq. 1's 0.2 m of its
    old place from the grasp to the release, and on its way back passes closer to it than at the grasp: the one
    run of samples holds two closest approaches, and the grasp's must be looked at too."""
    loc, frames, hand_t, hands = _scene(b=(1.0, 0.16, 0.8), back=((6.6, (1.02, 0.0, 0.8)),))
    assert cfg.detect.visits == "every" and cfg.detect.visit_rise_m > 0
    grasps = [c for c in candidates(loc, frames, hand_t, hands, cfg.detect, cfg.select.shape, steps=2) if c.kind == "grasp"]
    assert any(abs(c.contact_start_ns / S - 3.0) <= 0.1 for c in grasps)
    # The run's one closest approach (the pass after the release) misses it.
    one = dataclasses.replace(cfg.detect, visit_rise_m=0.0)
    grasps = [c for c in candidates(loc, frames, hand_t, hands, one, cfg.select.shape, steps=2) if c.kind == "grasp"]
    assert not any(abs(c.contact_start_ns / S - 3.0) <= 0.1 for c in grasps)


def test_a_hand_that_moves_a_distractor_beside_the_target_before_taking_it_does_not_hide_the_grasp(cfg: Config) -> None:
    """One step: at 1.0-1.5 s the hand moves a distractor standing 2 cm from the cup, passing nearer the cup's
    centre than when it takes it at 3.0 s. The paper's one closest approach (visits: closest) is then the pass, where
    the cup stays, and the grasp has no candidate; every visit's closest approach (the default) has it."""
    loc, frames, hand_t, hands = _scene()
    a, rest = np.array([1.0, 0.0, 0.8]), np.array([1.4, 0.2, 0.9])
    beside = a + [0.0, 0.02, 0.0]
    hands["right"] = _hand_path(hand_t, [(0, rest), (0.5, rest), (1.0, beside), (1.5, beside + [0.0, 0.15, 0.0]),
                                         (2.0, rest), (3.0, a + [0.04, 0, 0]), (3.4, a + [0.04, 0, 0]),
                                         (5.6, np.array([1.04, 0.5, 0.8])), (6.0, np.array([1.04, 0.5, 0.8])), (7.0, rest), (10, rest)])
    assert cfg.detect.visits == "every"
    result = choose(candidates(loc, frames, hand_t, hands, cfg.detect, cfg.select.shape), cfg.detect)
    assert result.grasp is not None and result.grasp.event_ns / S == pytest.approx(3.0, abs=0.15)
    closest = dataclasses.replace(cfg.detect, visits="closest")
    grasps = [c for c in candidates(loc, frames, hand_t, hands, closest, cfg.select.shape) if c.kind == "grasp"]
    assert not any(abs(c.contact_start_ns / S - 3.0) <= 0.15 for c in grasps)


def test_the_change_at_a_grasp_is_measured_once_the_hand_has_left_the_place(cfg: Config) -> None:
    """The cup is lifted slowly and stays in its voxel for 1.2 s after the hand's hold, longer than the smoothing
    window: just after the hold the existence has not yet fallen; once the hand has left the place, it has."""
    loc, frames, hand_t, hands = _scene(held_s=1.6, lift=((4.6, (1.04, 0.0, 0.9)),))
    assert cfg.detect.change_across == "visit"
    grasp = [c for c in candidates(loc, frames, hand_t, hands, cfg.detect, cfg.select.shape) if c.kind == "grasp"]
    assert grasp and max(c.change for c in grasp) >= 0.9
    dwell = dataclasses.replace(cfg.detect, change_across="dwell")
    found = candidates(loc, frames, hand_t, hands, dwell, cfg.select.shape)
    grasp = [c for c in found if c.kind == "grasp"]
    assert grasp and max(c.change for c in grasp) < 0.5
    # Just before the release the cup was seen nowhere (carried, hidden in the hand): that is its absence from B,
    # not a lack of evidence.
    release = [c for c in found if c.kind == "release"]
    assert release and max(c.change for c in release) >= 0.9


def test_a_hand_farther_than_the_threshold_gives_no_candidate(cfg: Config) -> None:
    loc, frames, hand_t, hands = _scene()
    far = {"left": hands["left"], "right": hands["right"] + np.array([0.0, 0.0, 0.3])}
    assert candidates(loc, frames, hand_t, far, cfg.detect, cfg.select.shape) == []


def test_a_voxel_needs_more_than_one_detection(cfg: Config) -> None:
    loc, frames, hand_t, hands = _scene()
    one = Locations(loc.det_stamp_ns[:1], loc.det_extent[:1], loc.obs_det[:1], loc.obs_voxel[:1], loc.obs_centroid[:1])
    assert candidates(one, frames, hand_t, hands, cfg.detect, cfg.select.shape) == []


def test_existence_smoothing_keeps_its_level() -> None:
    series = np.r_[np.ones(50), np.zeros(50)]
    stamps = np.arange(100, dtype=np.int64) * 100_000_000  # 10 Hz
    smooth = smooth_existence(series, stamps, 1.0)
    assert smooth[:44] == pytest.approx(1.0) and smooth[56:] == pytest.approx(0.0)
    assert 0.3 < smooth[50] < 0.7


def test_existence_smoothing_is_in_time_when_frames_are_sparse() -> None:
    """A detector that looked every second, then at 10 Hz: the window spans the same time either way."""
    t = np.r_[np.arange(0.0, 10.0, 1.0), np.arange(10.0, 12.0, 0.1)]
    stamps = (t * 1e9).astype(np.int64)
    smooth = smooth_existence(np.ones(len(t)), stamps, 2.0)
    assert smooth == pytest.approx(1.0)
    step = smooth_existence((t >= 10.5).astype(float), stamps, 2.0)
    assert step[t < 9.5].max() == 0.0 and step[-1] == pytest.approx(1.0)


def _cand(kind: str, start: float, end: float, hand: str = "right", pb: float = 0.9, pa: float = 0.1) -> Candidate:
    if kind == "release":
        pb, pa = pa, pb
    return Candidate((0, 0, 0), hand, int(start * S), int(start * S), int(end * S), 0.05, pb, pa, kind, (0.0, 0.0, 0.0), 5)


def test_a_release_before_the_grasp_is_not_paired_with_it(cfg: Config) -> None:
    early_release = _cand("release", 1.0, 1.5)
    grasp = _cand("grasp", 3.0, 3.5)
    late_release = dataclass_replace(_cand("release", 6.0, 6.5), pb=0.3, pa=0.6)
    result = choose([early_release, grasp, late_release], cfg.detect)
    assert result.grasp is grasp and result.release is late_release


def dataclass_replace(c: Candidate, **kw: float) -> Candidate:
    import dataclasses

    return dataclasses.replace(c, p_before=kw.get("pb", c.p_before), p_after=kw.get("pa", c.p_after))


def test_the_same_hand_is_preferred(cfg: Config) -> None:
    grasp = _cand("grasp", 3.0, 3.5, hand="left")
    right_release = _cand("release", 6.0, 6.5, hand="right")
    left_release = dataclass_replace(_cand("release", 6.0, 6.5, hand="left"), pb=0.4, pa=0.6)
    result = choose([grasp, right_release, left_release], cfg.detect)
    assert result.release is left_release


def test_a_hand_that_lingers_where_nothing_changes_is_not_the_grasp(cfg: Config) -> None:
    """Eq. 1's before and after span the whole recording, so a hand resting by the fridge seconds before it opens
    the door looks like a grasp too; the existence near its dwell does not change, nor does it hold near."""
    import dataclasses

    linger = dataclasses.replace(_cand("grasp", 2.0, 2.6), change=0.0, hold_distance_m=0.04)
    grasp = dataclasses.replace(_cand("grasp", 5.0, 5.2, pb=0.8), change=0.9, hold_distance_m=0.04)
    release = dataclasses.replace(_cand("release", 7.0, 7.5), change=0.9, hold_distance_m=0.04)
    assert choose([linger, grasp, release], cfg.detect).grasp is grasp
    # Of the candidates of one dwell, the one where the hand held nearest stands for it, not where it passed nearest.
    passed = dataclasses.replace(_cand("grasp", 5.0, 5.2), distance_m=0.02, hold_distance_m=0.08, change=0.9)
    held = dataclasses.replace(_cand("grasp", 5.0, 5.2), distance_m=0.05, hold_distance_m=0.05, change=0.9)
    assert choose([passed, held, release], cfg.detect).grasp is held


def test_circle_fit_recovers_a_door_swing() -> None:
    hinge, radius = np.array([1.0, -0.5, 0.9]), 0.45
    angles = np.linspace(0, 1.4, 40)
    path = hinge + radius * np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=1)
    path += np.random.default_rng(0).normal(0, 0.005, path.shape)
    circle = fit_circle(path)
    assert circle is not None
    assert circle.radius == pytest.approx(radius, abs=0.01)
    assert np.linalg.norm(circle.centre - hinge) < 0.015
    assert abs(circle.axis[2]) == pytest.approx(1.0, abs=0.01) and circle.axis[2] > 0
    assert circle.angle == pytest.approx(1.4, abs=0.05)


def test_waypoints_are_spaced_and_keep_the_ends() -> None:
    path = np.stack([np.linspace(0, 1, 101), np.zeros(101), np.zeros(101)], axis=1)
    wp = waypoints(path, 0.05)
    assert wp[0] == pytest.approx([0, 0, 0]) and wp[-1] == pytest.approx([1, 0, 0])
    assert np.all(np.diff(wp[:, 0]) <= 0.05 + 1e-9) and len(wp) == 21


def _reach_scene(overshoot: float) -> tuple[Locations, np.ndarray, np.ndarray, dict[str, np.ndarray], float, float]:
    """A cup of radius 4 cm seen from the camera at the origin; the hand reaches it from behind in one
    minimum-jerk movement that ends ``overshoot`` past the cup's back surface (the fingers closing).

    Returns the scene, the moment the fingertip meets the surface and the moment the hand comes to rest.
    """
    from foa_cli.geometry import min_jerk

    centre, radius = np.array([1.0, 0.0, 0.8]), 0.04
    theta = np.linspace(-1.3, 1.3, 9)
    front = np.array([[centre[0] - radius * np.cos(a), radius * np.sin(a), z] for a in theta for z in (0.76, 0.8, 0.84)])
    frames = np.arange(0, 8 * S, S // 5)
    start_x, rest_x, t0, t_rest = 1.5, centre[0] + radius - overshoot, 2.0, 3.2
    keep = frames / S < t_rest + 0.4  # the cup is carried away after the hold
    stamps = frames[keep]
    n = len(stamps)
    loc = Locations(stamps, np.full(n, radius), np.arange(n), np.tile(np.floor(centre / 0.15).astype(np.int64), (n, 1)),
                    np.tile(centre - np.array([radius * 0.8, 0, 0]), (n, 1)), np.repeat(np.arange(n), len(front)),
                    np.tile(front, (n, 1)), np.zeros((n, 3)))
    hand_t = np.arange(0, 8 * S, S // 30)
    s = np.clip((hand_t / S - t0) / (t_rest - t0), 0, 1)
    x = start_x + (rest_x - start_x) * min_jerk(s)
    right = np.stack([x, np.zeros_like(x), np.full_like(x, 0.8)], axis=1)
    right[hand_t / S > t_rest + 0.4] = [1.5, 0.3, 1.0]  # carried off: far from where the cup stood
    left = np.tile(np.array([1.4, -0.4, 0.9]), (len(hand_t), 1))
    touch = float(hand_t[np.argmax(x <= centre[0] + radius)] / S)
    return loc, frames, hand_t, {"left": left, "right": right}, touch, t_rest


def test_the_grasp_is_found_at_contact_not_where_the_deceleration_ends(cfg: Config) -> None:
    loc, frames, hand_t, hands, touch, rest = _reach_scene(overshoot=0.04)
    assert rest - touch >= 0.24  # they differ by a quarter of a second
    grasp = choose(candidates(loc, frames, hand_t, hands, cfg.detect, cfg.select.shape), cfg.detect).grasp
    assert grasp is not None and grasp.kind == "grasp" and grasp.rule == "surface"  # a round cup: its surface's crossing
    assert abs(grasp.event_ns / S - touch) <= 0.05
    # Without the cup's round section (contact: window), the middle of the surface's reach and the approach's end.
    window = dataclasses.replace(cfg.detect, contact="window")
    middle = choose(candidates(loc, frames, hand_t, hands, window, cfg.select.shape), window).grasp
    assert middle is not None and middle.rule == "window" and abs(middle.event_ns / S - touch) <= 0.15
    assert middle.window_ns[0] / S == pytest.approx(touch, abs=0.06)  # the surface's reach is the contact itself
    # The rule it replaced, the end of the approach, misses contact by about the difference.
    still = dataclasses.replace(cfg.detect, contact="stillness")
    late = choose(candidates(loc, frames, hand_t, hands, still, cfg.select.shape), still).grasp
    assert late is not None and late.event_ns / S - touch >= 0.18


def test_a_share_of_the_resting_depth_takes_contact_where_the_tip_was_that_deep(cfg: Config) -> None:
    """detect.surface_depth_share: contact where the tip was that share of its resting depth inside the surface,
    later than its crossing of the surface itself (the default) and before the hand comes to rest."""
    loc, frames, hand_t, hands, touch, rest = _reach_scene(overshoot=0.04)
    at = {}
    for share in (0.0, 0.5):
        over = dataclasses.replace(cfg.detect, surface_depth_share=share)
        grasp = choose(candidates(loc, frames, hand_t, hands, over, cfg.select.shape), over).grasp
        assert grasp is not None and grasp.rule == "surface"
        at[share] = grasp.event_ns / S
    assert at[0.0] == pytest.approx(touch, abs=0.05)
    assert at[0.0] + 0.04 <= at[0.5] < rest  # 2 cm deep of 4: the reach covers its last 4 cm in 0.27 s


def test_a_tip_that_jitters_out_of_the_surface_in_its_hold_was_in_contact_from_its_crossing(cfg: Config) -> None:
    """A tracker's jitter takes a tip that rests a centimetre or two inside the surface out of it and back for a
    few samples. The stay inside goes on across that (up to dwell_gap_s): the grasp is where the tip first crossed
    the surface, not where it came back in after the excursion (found there, it was cut to the approach's end,
    0.25 s late)."""
    loc, frames, hand_t, hands, touch, rest = _reach_scene(overshoot=0.02)
    right = hands["right"].copy()
    out = (hand_t / S > rest + 0.05) & (hand_t / S <= rest + 0.15)  # 3 samples at 30 Hz, 1.5 cm outside the cup
    right[out, 0] += 0.035
    hands = {**hands, "right": right}
    grasp = choose(candidates(loc, frames, hand_t, hands, cfg.detect, cfg.select.shape), cfg.detect).grasp
    assert grasp is not None and grasp.rule == "surface"
    assert abs(grasp.event_ns / S - touch) <= 0.08
    # Where the excursion is longer than dwell_gap_s, the tip left the surface: the crossing is the one after it.
    longer = dataclasses.replace(cfg.detect, dwell_gap_s=0.05)
    late = choose(candidates(loc, frames, hand_t, hands, longer, cfg.select.shape), longer).grasp
    assert late is not None and late.event_ns / S - touch >= 0.15


def test_a_hand_that_stops_on_the_surface_is_in_contact_when_it_stops(cfg: Config) -> None:
    loc, frames, hand_t, hands, touch, rest = _reach_scene(overshoot=0.0)
    grasp = choose(candidates(loc, frames, hand_t, hands, cfg.detect, cfg.select.shape), cfg.detect).grasp
    assert grasp is not None and grasp.rule == "surface"
    assert abs(grasp.event_ns / S - touch) <= 0.1


def test_the_slide_template_gets_the_hands_direction_and_distance() -> None:
    from foa_cli.stages.encode.templates import position_parameters

    t = np.linspace(0, 1, 40)[:, None]
    path = np.array([0.9, -0.2, 0.8]) + t * np.array([0.0, 0.3, 0.0]) + np.random.default_rng(0).normal(0, 0.001, (40, 3))
    path[5] = np.nan  # a dropped tracker sample
    params = position_parameters("slide", path, 0.05)
    assert params["distance"] == pytest.approx(0.3, abs=0.01)
    assert params["direction"] == pytest.approx([0.0, 1.0, 0.0], abs=0.02)
    assert position_parameters("slide", np.full((3, 3), np.nan), 0.05) == {"direction": None, "distance": None}


def test_a_cups_seen_arc_gives_its_round_section_and_a_door_none(cfg: Config) -> None:
    from foa_cli.stages.select.shape import round_shape

    rng = np.random.default_rng(1)
    cam = np.zeros(3)
    centre, radius = np.array([1.0, 0.1]), 0.045
    theta = rng.uniform(-1.2, 1.2, 400)  # the front arc the camera sees, with 2 mm of depth noise
    arc = np.column_stack([centre[0] - radius * np.cos(theta), centre[1] + radius * np.sin(theta), rng.uniform(0.75, 0.85, 400)])
    arc[:, 0] += rng.normal(0, 0.002, 400)
    section = round_shape(arc, cam, 0.8, cfg.select.shape)
    assert section is not None
    assert section.radius == pytest.approx(radius, abs=0.005) and np.linalg.norm(section.centre - centre) < 0.005
    back = np.array([[centre[0] + radius + 0.01, centre[1], 0.8], [centre[0] + radius - 0.02, centre[1], 0.8]])
    assert section.signed_distance(back) == pytest.approx([0.01, -0.02], abs=0.005)  # the unseen back, outside and inside
    door = np.column_stack([np.full(400, 1.2) + rng.normal(0, 0.002, 400), rng.uniform(-0.3, 0.3, 400), rng.uniform(0.7, 0.9, 400)])
    assert round_shape(door, cam, 0.8, cfg.select.shape) is None
    # An apple's front (a sphere seen from the camera): a sphere fits it better than any slice's circle.
    u = rng.uniform(-1.2, 1.2, (2, 600))
    ball = np.array([1.0, -0.1, 0.8]) + 0.04 * np.column_stack([-np.cos(u[0]) * np.cos(u[1]), np.sin(u[0]) * np.cos(u[1]), np.sin(u[1])])
    apple = round_shape(ball + rng.normal(0, 0.001, ball.shape), cam, 0.81, cfg.select.shape)
    assert apple is not None and len(apple.centre) == 3 and apple.radius == pytest.approx(0.04, abs=0.003)


def test_a_microwaves_front_with_a_round_handle_is_not_round(cfg: Config) -> None:
    """The handle's bump fits a small circle that holds enough of the front's points, but no object one hand
    grasps is seen 40 cm wide: the surface rule must not take the handle for a cup (it took the crossing 0.25 s late)."""
    from foa_cli.stages.select.shape import round_shape

    rng = np.random.default_rng(2)
    cam = np.zeros(3)
    front = np.column_stack([np.full(300, 1.2), rng.uniform(-0.2, 0.2, 300), rng.uniform(0.7, 0.9, 300)])
    theta = rng.uniform(-1.3, 1.3, 700)  # a handle 2 cm in radius standing 4 cm out of the front
    handle = np.column_stack([1.16 - 0.02 * np.cos(theta), 0.15 + 0.02 * np.sin(theta), rng.uniform(0.7, 0.9, 700)])
    points = np.concatenate([front, handle]) + rng.normal(0, 0.001, (1000, 3))
    assert round_shape(handle + rng.normal(0, 0.001, handle.shape), cam, 0.8, cfg.select.shape) is not None  # alone, it is
    assert round_shape(points, cam, 0.8, cfg.select.shape) is None


def _shifted_hold(shift_s: float, depart_s: float) -> tuple[np.ndarray, np.ndarray]:
    """A hand tip at 15 Hz: a reach into a hold at the origin's side, the tracker's tip shifting 2.5 cm within the
    hold at ``shift_s`` (an inferred joint drifting off, as a real tracker's does), the departure at ``depart_s``."""
    from foa_cli.geometry import min_jerk

    secs = np.arange(0, 6, 1 / 15)
    hold = np.array([1.0, 0.0, 0.8])
    reach = min_jerk(np.clip((secs - 1.0) / 1.0, 0, 1))[:, None]
    leave = min_jerk(np.clip((secs - depart_s) / 0.8, 0, 1))[:, None]
    tips = hold + (1 - reach) * np.array([0.4, 0.3, 0.1]) + leave * np.array([0.3, 0.0, 0.15])
    tips[(secs >= shift_s)] += np.array([0.02, 0.015, 0.0])
    tips += np.random.default_rng(3).normal(0, 0.002, tips.shape)  # a still joint's jitter
    return secs, tips


def test_the_departure_is_measured_from_where_the_hand_left_not_from_a_shift_within_the_hold(cfg: Config) -> None:
    from foa_cli.stages.detect.contact import dwell

    secs, tips = _shifted_hold(shift_s=3.6, depart_s=4.0)
    i = int(np.searchsorted(secs, 2.8))
    start, end, _ = dwell(secs, tips, i, (0, len(secs) - 1), cfg.detect)
    assert start == pytest.approx(2.0, abs=0.12)
    assert end == pytest.approx(4.0, abs=0.07)
    # Measured from the hold's middle, the shift looked like the departure begun.
    middle = dataclasses.replace(cfg.detect, dwell_end_s=0.0)
    _, early, _ = dwell(secs, tips, i, (0, len(secs) - 1), middle)
    assert early <= 4.0 - 0.15


@pytest.mark.parametrize("hz", [15.0, 30.0])
def test_a_withdrawal_that_starts_slowly_is_found_where_it_starts(hz: float, cfg: Config) -> None:
    # The hand leaves in one long movement (45 cm in 1.3 s): it is still within the contact margin 0.25 s after it
    # began, so the dwell's last samples are on the way. Measured from them, the departure seemed to begin
    # 0.1-0.2 s late; measured again from before the start first found, it begins where it does.
    from foa_cli.geometry import min_jerk
    from foa_cli.stages.detect.contact import dwell

    secs = np.arange(0, 7, 1 / hz)
    hold = np.array([1.0, 0.0, 0.8])
    reach = min_jerk(np.clip((secs - 1.0) / 1.1, 0, 1))[:, None]
    leave = min_jerk(np.clip((secs - 3.5) / 1.3, 0, 1))[:, None]
    tips = hold + (1 - reach) * np.array([0.4, 0.3, 0.1]) + leave * np.array([0.35, 0.2, 0.2])
    tips += np.random.default_rng(5).normal(0, 0.002, tips.shape)
    i = int(np.searchsorted(secs, 2.8))
    _, end, _ = dwell(secs, tips, i, (0, len(secs) - 1), cfg.detect)
    assert cfg.detect.departure_refits >= 1
    assert end == pytest.approx(3.5, abs=0.06)
    once = dataclasses.replace(cfg.detect, departure_refits=0)
    _, late, _ = dwell(secs, tips, i, (0, len(secs) - 1), once)
    assert late >= 3.5 + 0.08


def test_under_a_videos_jitter_the_hold_is_found_where_the_hand_holds_not_where_it_still_moves(cfg: Config) -> None:
    """A hand tip that jitters by 1.5 cm an axis (a hand 8 px long in a plain video) ends a door's swing at 0.25 m/s and
    holds the handle for 1 s. Over +-0.15 s, the moving hand's spread is about its jitter, as the holding hand's is, so the
    stillest moment by spread fell in the swing in 11 of 50 draws: the hold was cut short there and the release found
    0.7-1.1 s early (plane-s0's open recordings). The displacement between the medians before and after a moment
    averages the jitter out."""
    from foa_cli.stages.detect.contact import _stillest

    secs = np.arange(0.0, 3.0, 1 / 30)
    x = np.where(secs < 1.0, 0.25 * (secs - 1.0), 0.0) + np.where(secs > 2.0, 0.5 * (secs - 2.0), 0.0)
    path = np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1)
    i = int(np.searchsorted(secs, 0.85))  # Eq. 1's closest approach, late in the swing
    found = {"displacement": 0, "spread": 0}
    for seed in range(50):
        tips = path + np.random.default_rng(seed).normal(0, 0.015, path.shape) * np.array([1, 1, 0])
        for mode in found:
            k = _stillest(secs, tips, i, (0, len(secs) - 1), dataclasses.replace(cfg.detect, still_by=mode))
            found[mode] += int(1.0 <= secs[k] <= 2.0)
    assert found["displacement"] == 50
    assert found["spread"] <= 45


@pytest.mark.parametrize("hz, samples", [(15.0, 3), (30.0, 6)])
def test_the_excursion_limit_in_samples_is_rounded_not_truncated(hz: float, samples: int) -> None:
    """0.2 s at 15 Hz is 3 samples. A tracker's stamps are whole nanoseconds (66,666,667 ns apart), so 0.2 s over
    their spacing is 2.99999...; truncated, the dwell bridged 2 samples (0.13 s) where the surface crossing's walk
    bridged 3."""
    from foa_cli.config import load_config
    from foa_cli.stages.detect.contact import gap_samples

    cfg = load_config().detect
    stamps = np.round(np.arange(60) * 1e9 / hz).astype(np.int64)
    assert gap_samples((stamps - stamps[0]) / 1e9, dataclasses.replace(cfg, dwell_gap_s=0.2)) == samples
    assert gap_samples(np.zeros(5), cfg) == 0 and gap_samples(np.zeros(1), cfg) == 0  # no spacing: no excursion


def test_a_hand_that_never_held_still_is_not_the_release(cfg: Config) -> None:
    """In the image plane a hand mid-swing on a door's silhouette can seem to dwell: jitter makes a run of samples
    near one spot, the existence changes across it, and it holds nearer the cell than the true release. It moved
    more than the contact margin across its stillest moment, so it never held there."""
    import dataclasses

    loc, frames, hand_t, hands = _scene()
    found = choose(candidates(loc, frames, hand_t, hands, cfg.detect, cfg.select.shape), cfg.detect)
    assert found.grasp is not None and found.release is not None
    assert found.grasp.hold_motion_m < 0.01 and found.release.hold_motion_m < 0.01  # a hold, as a hand holds
    grasp = dataclasses.replace(_cand("grasp", 2.0, 2.5), change=0.9, hold_distance_m=0.04)
    swing = dataclasses.replace(_cand("release", 3.4, 3.6, pb=0.95), change=0.9, hold_distance_m=0.02,
                                hold_motion_m=cfg.detect.contact_margin_m * 2)
    held = dataclasses.replace(_cand("release", 4.0, 4.5, pb=0.6), change=0.5, hold_distance_m=0.15, hold_motion_m=0.002)
    assert choose([grasp, swing, held], cfg.detect).release is held
    still = dataclasses.replace(swing, hold_motion_m=0.002)
    assert choose([grasp, still, held], cfg.detect).release is still


def test_where_the_surface_never_shows_the_tip_leaving_the_release_window_ends_where_the_hand_has_moved_away(
        cfg: Config) -> None:
    """A target whose surface says nothing of the tip (none known here; in the image plane, a hand that stays on a
    door's pixels as it leaves): the release's window ends where the hand itself is closure_m from where it began
    to leave, its middle taken, not the departure's start alone. A decelerating hand's fingertip, 1-4 cm inside
    the grip, leaves the surface there (plane-s0's open recordings: 10 of 22 such releases 0.2-0.3 s early)."""
    from foa_cli.geometry import min_jerk

    loc, frames, hand_t, hands = _scene()
    secs = hand_t / S
    start, rest = np.array([1.04, 0.5, 0.8]), np.array([1.4, 0.2, 0.9])  # (where the scene holds the cup at B)
    leave = min_jerk(np.clip((secs - 6.0) / 1.3, 0, 1))[:, None]
    after = secs >= 6.0
    hands["right"][after] = (start + leave * (rest - start))[after]
    grid = np.linspace(0, 1.3, 13001)
    moved = 6.0 + grid[np.argmax(min_jerk(grid / 1.3) * np.linalg.norm(rest - start) >= cfg.detect.closure_m)]
    assert moved - 6.0 >= 0.2  # a slow start: 1.5 cm in a fifth of a second
    release = choose(candidates(loc, frames, hand_t, hands, cfg.detect, cfg.select.shape), cfg.detect).release
    assert release is not None and release.rule == "window"
    assert release.window_ns[0] / S == pytest.approx(6.0, abs=0.07)
    assert release.window_ns[1] / S == pytest.approx(moved, abs=0.05)
    assert release.event_ns / S == pytest.approx((6.0 + moved) / 2, abs=0.06)
    alone = dataclasses.replace(cfg.detect, travel_fallback=False)
    at_start = choose(candidates(loc, frames, hand_t, hands, alone, cfg.select.shape), alone).release
    assert at_start is not None and at_start.rule == "approach" and at_start.event_ns / S <= 6.07
