"""select.measure.look: where and when a network detector looks (the FoA saving the detector's time)."""

from __future__ import annotations

import numpy as np

from foa_cli.config import LookConfig
from foa_cli.detectors import Box
from foa_cli.stages.select.detections import near_box, remembered, worth_a_look

S = 1_000_000_000
CFG = LookConfig(every_s=2.0, near_scale=2.0, near_score=0.3, coarse_share=0.25, linger_s=1.0, remember_s=2.0)
SIZE = (960, 540)
CUP = Box("cup", 0.8, 500.0, 300.0, 40.0, 50.0)
FRIDGE = Box("refrigerator", 0.9, 200.0, 270.0, 300.0, 500.0)


def hands(*px: tuple[float, float]) -> np.ndarray:
    return np.array(px, dtype=np.float64).reshape(-1, 2)


def test_it_looks_at_the_first_frame_and_then_every_so_often() -> None:
    far = near_box(hands((900.0, 50.0)), [CUP], SIZE, CFG)
    assert far is None
    assert worth_a_look(0, None, far, None, CFG) is True
    assert worth_a_look(S, 0, far, None, CFG) is None
    assert worth_a_look(2 * S, 0, far, None, CFG) is True


def test_a_hand_near_a_small_object_gets_the_native_pass_and_near_a_large_one_every_pass() -> None:
    assert near_box(hands((530.0, 330.0)), [CUP], SIZE, CFG) is False  # within the cup's box scaled by 2
    assert near_box(hands((560.0, 300.0)), [CUP], SIZE, CFG) is None  # beyond it
    assert near_box(hands((250.0, 100.0)), [CUP, FRIDGE], SIZE, CFG) is True
    assert worth_a_look(S, 0, False, None, CFG) is False and worth_a_look(S, 0, True, None, CFG) is True


def test_it_goes_on_looking_for_a_while_after_the_hand_was_near() -> None:
    assert worth_a_look(S, 0, None, (S // 5, True), CFG) is True
    assert worth_a_look(S, 0, None, (S // 5, False), CFG) is False
    assert worth_a_look(3 * S // 2, S, None, (S // 5, False), CFG) is None  # 1.3 s after


def test_the_demonstrators_own_box_weak_boxes_and_other_classes_are_no_reason_to_look() -> None:
    person = Box("person", 0.99, 480.0, 270.0, 400.0, 540.0)
    weak = Box("cup", 0.2, 500.0, 300.0, 40.0, 50.0)
    at_cup = hands((500.0, 300.0))
    assert near_box(at_cup, [person, weak], SIZE, CFG) is None
    assert near_box(at_cup, [CUP], SIZE, CFG, frozenset({"apple"})) is None
    assert near_box(at_cup, [CUP], SIZE, CFG, frozenset({"cup"})) is False


def test_every_s_zero_looks_at_every_frame() -> None:
    cfg = LookConfig(every_s=0.0, near_scale=2.0, near_score=0.3, coarse_share=0.25, linger_s=1.0, remember_s=2.0)
    assert all(worth_a_look(k * S // 5, 0, None, None, cfg) is True for k in range(1, 10))


def test_the_boxes_of_the_frames_looked_at_within_remember_s_count_for_near() -> None:
    """One look without the cup's box (its score flickered) must not make the reaching hand's frames unwatched."""
    looks = [(0, [CUP]), (S, []), (3 * S // 2, [FRIDGE])]
    kept = remembered(looks, 2 * S, CFG)
    assert [t for t, _ in kept] == [0, S, 3 * S // 2]
    hand = np.array([[500.0, 300.0]])
    assert near_box(hand, [b for _, bs in kept for b in bs], SIZE, CFG, frozenset({"cup"})) is False  # the cup, small
    assert near_box(hand, looks[1][1], SIZE, CFG, frozenset({"cup"})) is None  # the last look alone: unwatched
    later = remembered(looks, 3 * S + S // 2, CFG)
    assert [t for t, _ in later] == [3 * S // 2]  # older than remember_s: forgotten
    assert remembered(looks, 10 * S, CFG) == looks[-1:]  # the last look is kept however old
