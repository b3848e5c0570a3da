"""The object selector's FoA on constructed detections: name, colour, and the hysteresis over weak scores."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pytest

from foa_cli.config import ConfigError, load_config
from foa_cli.stages.parse.parser import Target
from foa_cli.stages.select.foa import hysteresis, match_class, select_target

S = 1_000_000_000


@dataclass
class Table:
    stamp_ns: np.ndarray
    class_id: np.ndarray
    score: np.ndarray
    color: np.ndarray
    xyz: np.ndarray
    extent: np.ndarray


def _table(rows: list[tuple[float, str, float, str, tuple[float, float, float]]], extent: float = 0.04) -> Table:
    return Table(np.array([int(t * S) for t, *_ in rows], dtype=np.int64), np.array([r[1] for r in rows]),
                 np.array([r[2] for r in rows]), np.array([r[3] for r in rows]), np.array([r[4] for r in rows], dtype=float),
                 np.full(len(rows), extent))


A, B, FAR = (1.0, 0.0, 0.8), (1.0, 0.5, 0.8), (0.4, -0.6, 0.8)


def _apple_scene() -> Table:
    """A red apple seen confidently at A, carried to B, where the detector's score drops below min_score."""
    rows = [(t / 5, "apple", 0.5, "red", A) for t in range(10)]
    rows += [(2.0 + k / 5, "apple", 0.6, "red", (1.0, 0.1 * k, 0.8)) for k in range(1, 5)]
    rows += [(3.0 + t / 5, "apple", 0.15, "red", B) for t in range(10)]  # weak, continuing the carry
    rows += [(t / 5, "apple", 0.2, "red", FAR) for t in range(20)]  # weak, never confident: a ghost
    rows += [(1.0, "apple", 0.9, "green", B)]  # another colour
    rows += [(t / 5, "person", 0.15, "blue", (1.5, 0.0, 1.0)) for t in range(20)]  # weak, another class
    return _table(rows)


def test_weak_detections_that_continue_the_target_count() -> None:
    cfg = load_config().select
    table = _apple_scene()
    sel = select_target(table, Target("apple", {"color": "red"}), "apple", cfg)
    at_b = np.all(table.xyz == B, axis=1) & (table.color == "red")
    assert sel.target_mask[at_b].all()  # the weak run at B continues the confident carry
    at_far = np.all(table.xyz == FAR, axis=1)
    assert not sel.target_mask[at_far].any()  # a weak object never seen confidently is not the target
    assert not sel.target_mask[table.color == "green"].any()
    assert not sel.kept[table.class_id == "person"].any()  # other classes keep the confident threshold
    assert sel.kept[(table.class_id == "apple") & (table.score >= cfg.foa.min_score)].all()


def test_a_mistaken_class_counts_only_where_it_continues_the_target() -> None:
    cfg = load_config().select
    assert "kite" in cfg.foa.confusions["apple"]
    rows = [(t / 5, "apple", 0.5, "red", A) for t in range(10)]
    rows += [(2.0 + t / 5, "kite", 0.4, "red", A) for t in range(10)]  # the same apple, called a kite
    rows += [(t / 5, "kite", 0.9, "red", FAR) for t in range(10)]  # a kite of its own, never called an apple
    table = _table(rows)
    sel = select_target(table, Target("apple", {"color": "red"}), "apple", cfg)
    kites = table.class_id == "kite"
    assert sel.target_mask[kites & np.all(table.xyz == A, axis=1)].all()
    assert not sel.target_mask[kites & np.all(table.xyz == FAR, axis=1)].any()
    assert sel.kept[kites].all()  # confident kites stay kites for everything else


def test_weak_score_equal_to_min_score_counts_confident_detections_only() -> None:
    base = load_config().select
    cfg = replace(base, foa=replace(base.foa, weak_score=0.3))
    table = _apple_scene()
    sel = select_target(table, Target("apple", {"color": "red"}), "apple", cfg)
    assert np.array_equal(sel.target_mask, (table.class_id == "apple") & (table.color == "red") & (table.score >= 0.3))


def test_hysteresis_chains_both_ways_and_respects_the_gap() -> None:
    stamps = np.array([0, 1, 2, 3, 4, 10, 11], dtype=np.int64) * S // 2
    xyz = np.array([[0, 0, 0], [0.05, 0, 0], [0.1, 0, 0], [0.15, 0, 0], [0.2, 0, 0], [0.2, 0, 0], [0.2, 0, 0]], float)
    strong = np.array([False, False, True, False, False, False, False])
    weak = ~strong
    counted = hysteresis(stamps, xyz, strong, weak, radius=0.06, gap_ns=S)
    # 0..4 chain to the strong one at 2 in both directions; 10 and 11 are 3 s after the last counted one.
    assert counted.tolist() == [True, True, True, True, True, False, False]
    assert hysteresis(stamps, xyz, strong, weak, radius=0.01, gap_ns=S).tolist() == strong.tolist()


def test_weak_score_above_min_score_is_refused() -> None:
    with pytest.raises(ConfigError, match="weak_score"):
        load_config(None, ("select.foa.weak_score=0.5",))


@pytest.mark.parametrize(("name", "klass"), [("mug", "cup"), ("coffee mug", "cup"), ("fridge", "refrigerator"),
                                             ("apples", "apple"), ("red cup", "cup"), ("spaceship", None)])
def test_names_match_classes_through_synonyms(name: str, klass: str) -> None:
    classes = ["apple", "cup", "refrigerator", "person"]
    assert match_class(Target(name, {}), classes, load_config().select.foa.synonyms) == klass


def test_a_large_objects_weak_detections_may_move_by_a_share_of_its_extent() -> None:
    """A fridge's mean position jumps as its door swings: its continuation radius grows with its extent."""
    cfg = load_config().select
    rows = [(t / 5, "refrigerator", 0.6, "white", (2.0, -1.6, 0.9)) for t in range(5)]
    rows += [(1.0 + k / 5, "refrigerator", 0.15, "white", (2.0 - 0.15 * k, -1.6 + 0.05 * k, 0.9)) for k in range(1, 6)]
    fridge = select_target(_table(rows, extent=0.8), Target("fridge", {}), "refrigerator", cfg)
    assert fridge.target_mask.all()  # 0.16 m a step, within a quarter of 0.8 m
    cup = select_target(_table(rows, extent=0.04), Target("fridge", {}), "refrigerator", cfg)
    assert cup.target_mask.tolist() == [True] * 5 + [False] * 5  # a small object's radius stays weak_radius_m


def test_another_object_inside_a_box_is_left_out_of_its_points() -> None:
    """A cup (its own detection) before a microwave, at nearly the microwave's depth: the microwave's points and
    position leave the cup's pixels out, as long as enough of the microwave is left."""
    from foa_cli.recording.types import Box
    from foa_cli.stages.select.detections import inner_boxes
    from foa_cli.stages.select.measure import measure

    cfg = load_config().select.measure
    h, w, f = 120, 160, 100.0
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    rays = np.stack([(u - w / 2) / f, (v - h / 2) / f], axis=-1)
    depth = np.full((h, w), 3.0, np.float32)  # the wall
    depth[20:100, 20:140] = 1.0  # the microwave's front
    depth[60:80, 100:120] = 0.95  # the cup, inside its box and its depth band
    colour = np.full((h, w, 3), 200, np.uint8)
    colour[20:100, 20:140] = (60, 60, 60)
    colour[60:80, 100:120] = (40, 40, 200)
    microwave, cup = Box("microwave", 0.9, 80, 60, 120, 80), Box("cup", 0.8, 110, 70, 20, 20)
    holes = inner_boxes(microwave, [microwave, cup], cfg.inner_share)
    assert holes.tolist() == [[110.0, 70.0, 20.0, 20.0]]
    assert inner_boxes(cup, [microwave, cup], cfg.inner_share).shape == (0, 4)  # a larger box is no hole in a smaller
    box = np.array([80.0, 60.0, 120.0, 80.0])
    with_cup = measure(colour, depth, rays, box, np.eye(4), f, cfg)
    without = measure(colour, depth, rays, box, np.eye(4), f, cfg, holes=holes)
    assert (with_cup.surface[:, 2] < 0.97).any() or with_cup.n_points > without.n_points
    assert without.n_points > 0 and not (without.surface[:, 2] < 0.97).any()
    assert without.xyz[0] < with_cup.xyz[0]  # the cup, right of the centre, no longer pulls the position toward it


def test_a_larger_object_set_in_front_of_a_box_is_left_out_of_its_colour_and_points() -> None:
    """A green bottle set down before a black bowl hides the bowl's middle: its box is larger than the bowl's, so
    it is no inner box, but it stands 0.2 m nearer, and its pixels are not the bowl's colour or 3D. A box that
    overlaps at the bowl's own depth (another detection of the bowl, or a box behind it) is left in."""
    from foa_cli.recording.types import Box
    from foa_cli.stages.select.detections import inner_boxes, overlapping_boxes
    from foa_cli.stages.select.measure import measure

    cfg = load_config().select.measure
    h, w, f = 120, 160, 200.0
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    rays = np.stack([(u - w / 2) / f, (v - h / 2) / f], axis=-1)
    depth = np.full((h, w), 3.0, np.float32)  # the wall
    colour = np.full((h, w, 3), 200, np.uint8)
    depth[50:70, 60:90] = 1.2  # the bowl
    colour[50:70, 60:90] = (20, 20, 20)
    depth[40:80, 66:84] = 1.0  # the bottle before it, taller than it and more than half as wide
    colour[40:80, 66:84] = (40, 180, 40)
    bowl, bottle = Box("bowl", 0.8, 75, 60, 30, 20), Box("bottle", 0.8, 75, 60, 18, 40)
    assert inner_boxes(bowl, [bowl, bottle], cfg.inner_share).shape == (0, 4)
    others = [bowl, bottle, Box("person", 0.9, 75, 60, 100, 100), Box("bowl", 0.2, 75, 62, 36, 26),
              Box("dining table", 0.5, 80, 90, 160, 60), Box("cup", 0.2, 76, 61, 28, 20)]
    front = overlapping_boxes(bowl, others, cfg.occluder_area, cfg.occluder_max_iou)
    # Neither the demonstrator's box, nor a looser second box of the bowl, nor a table's that runs under it, nor
    # the detector's box of the bowl itself under another class (nearly the same box) is one.
    assert front.tolist() == [[75.0, 60.0, 18.0, 40.0]]
    assert overlapping_boxes(bowl, others, 0.0, cfg.occluder_max_iou).shape == (0, 4)
    assert len(overlapping_boxes(bowl, others, cfg.occluder_area, 1.01)) == 2  # the cup's box, were it let in
    box = np.array([75.0, 60.0, 30.0, 20.0])
    before = measure(colour, depth, rays, box, np.eye(4), f, cfg)
    after = measure(colour, depth, rays, box, np.eye(4), f, cfg, overlaps=front)
    assert before.color == "green" and before.xyz[2] < 1.1  # the bottle's colour and depth were the bowl's
    assert after.color == "black" and abs(after.xyz[2] - 1.2) < 0.05
    behind = np.array([[75.0, 60.0, 18.0, 40.0]])
    depth[40:80, 66:84] = 1.2  # the same box, at the bowl's depth: the bowl's own pixels, kept
    colour[40:80, 66:84] = (20, 20, 20)
    kept = measure(colour, depth, rays, box, np.eye(4), f, cfg, overlaps=behind)
    assert kept.n_points == measure(colour, depth, rays, box, np.eye(4), f, cfg).n_points


def test_a_large_boxs_support_surface_is_not_its_object() -> None:
    """A fridge's box holding half a table top: with up known, the table's points are left out of the fridge's;
    without it, or for a box of vertical faces alone, nothing is."""
    from foa_cli.stages.select.measure import measure, off_support

    rng = np.random.default_rng(0)
    face = np.stack([np.full(1000, 1.0), rng.uniform(-0.4, 0.4, 1000), rng.uniform(0.0, 1.8, 1000)], axis=1)
    table = np.stack([rng.uniform(0.4, 1.0, 500), rng.uniform(0.0, 0.6, 500), rng.normal(0.78, 0.003, 500)], axis=1)
    cfg = load_config().select.measure
    up = np.array([0.0, 0.0, 1.0])
    keep = off_support(np.concatenate([face, table]) @ up, cfg.support_share, cfg.support_band_m, cfg.min_points)
    assert not keep[1000:].any()  # the table top
    assert keep[:1000].mean() > 0.95  # the face, less its points at the table's height
    assert off_support(face @ up, cfg.support_share, cfg.support_band_m, cfg.min_points).all()
    # Through measure: the camera's frame is the environment's, its y down; the box's upper half a wall at 2 m (the
    # fridge's front), its lower half a floor-like plane 0.5 m below the camera.
    h, w, f = 120, 160, 100.0
    u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
    rays = np.stack([(u - w / 2) / f, (v - h / 2) / f], axis=-1)
    depth = np.full((h, w), 2.0, np.float32)
    rows = np.arange(70, h)
    depth[70:, :] = (0.5 * f / (rows - h / 2))[:, None]
    depth[(depth < 1.0) | (depth > 3.0)] = np.nan  # the plane's near and far parts: outside the box's depth band
    colour = np.full((h, w, 3), 150, np.uint8)
    box = np.array([80.0, 60.0, 160.0, 120.0])
    kept = measure(colour, depth, rays, box, np.eye(4), f, cfg, up=np.array([0.0, -1.0, 0.0]))
    every = measure(colour, depth, rays, box, np.eye(4), f, cfg)
    on_plane = lambda m: int((np.abs(m.surface[:, 1] - 0.5) < 0.02).sum())  # noqa: E731
    assert on_plane(every) > 0 and on_plane(kept) == 0
    assert kept.n_points > 0


def test_in_the_image_plane_a_detection_occupies_its_silhouettes_sides() -> None:
    """A fridge's pixels, in cells: with the door open they still cover the cells where the door was, but the
    silhouette's free side has moved (the cells Eq. 1 sees emptied where the hand took the handle)."""
    from foa_cli.stages.select.measure import Measurement, silhouette_sides

    def fridge(left: int) -> Measurement:
        cells = np.array([[x, y, 6] for y in range(2, 6) for x in range(left, 15)], dtype=np.int64)
        counts = np.full(len(cells), 40, np.int64)
        counts[0] = 3  # a cell with a few stray pixels is no side
        return Measurement("white", np.zeros(3), int(counts.sum()), 0.5, cells, counts, cells * 0.15 + 0.075,
                           np.zeros((0, 3)))

    closed, opened = (silhouette_sides(fridge(left), 8) for left in (10, 8))
    assert {tuple(c) for c in closed.voxels} == {(x, y, 6) for y in range(2, 6) for x in (10, 14)} - {(10, 2, 6)} | {(11, 2, 6)}
    assert {tuple(c) for c in opened.voxels} == {(x, y, 6) for y in range(2, 6) for x in (8, 14)} - {(8, 2, 6)} | {(9, 2, 6)}
    assert not ({tuple(c) for c in closed.voxels} & {tuple(c) for c in opened.voxels} & {(10, 3, 6), (10, 4, 6)})
