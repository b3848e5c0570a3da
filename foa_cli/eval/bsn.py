"""A BSN-style baseline (Lin et al. 2018): the temporal evaluation module, in torch.

Per time step (the skeleton's stamps) it sees features that need no
instruction: both hands' speeds and heights, each hand's distance to the
nearest detected object, the detected objects' motion and count, and, as the
paper gave BSN the object-class index, the target's class as one normalised
number and the distance of each hand to the nearest detection of that class.
Three conv1d layers predict a start and an end probability per step; the
grasp is the most probable start, the release the most probable end after it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import numpy as np

from foa_cli.errors import ArtifactError, UsageError
from foa_cli.recording.types import Skeleton

FEATURES = 11  # 10 from the recording (features), and the target's class (with_class)
SCHEMA = "foa.bsn/v2"  # v2: the model keeps the class vocabulary it was trained with


@dataclass(frozen=True)
class Model:
    """A trained BSN baseline and the target classes it knows, in the order its class feature numbers them."""

    net: Any
    classes: tuple[str, ...]


@dataclass(frozen=True)
class Sequence:
    """One recording's features (T x FEATURES) on the skeleton's stamps, with its labels when known."""

    stamps_ns: np.ndarray
    x: np.ndarray
    start: Optional[int] = None
    end: Optional[int] = None


def _nearest(points: np.ndarray, tips: np.ndarray) -> np.ndarray:
    if len(points) == 0:
        return np.full(len(tips), 2.0)
    d = np.linalg.norm(tips[:, None, :] - points[None, :, :], axis=2)
    result: np.ndarray = np.minimum(np.nanmin(d, axis=1), 2.0)
    return result


def features(arrays: dict[str, Any], skeleton: Skeleton, target_class: str, handtips: tuple[int, int],
             min_score: float) -> np.ndarray:
    """Per-step features from detections.npz arrays and the skeleton (T x FEATURES - 1), detections from ``min_score``.

    The target's class tells which detections are the target's; the class
    feature itself is appended by :func:`with_class`, with the vocabulary of
    the model that reads it.
    """
    st = skeleton.stamps_ns
    secs = (st - st[0]) / 1e9
    cols = []
    tips = []
    for j in handtips:
        p = skeleton.joint(j).copy()
        for k in range(3):  # fill tracker drop-outs by interpolation
            ok = np.isfinite(p[:, k])
            p[:, k] = np.interp(secs, secs[ok], p[ok, k]) if ok.any() else 0.0
        tips.append(p)
        v = np.gradient(p, secs, axis=0) if len(secs) > 1 else np.zeros_like(p)
        cols += [np.linalg.norm(v, axis=1), p[:, 2]]
    frames = arrays["frame_stamp_ns"]
    has = np.all(np.isfinite(arrays["xyz"]), axis=1) & (arrays["score"] >= min_score)
    frame_of = np.clip(np.searchsorted(frames, st), 0, max(len(frames) - 1, 0))
    per_frame_all, per_frame_target, counts, motion = [], [], np.zeros(len(frames)), np.zeros(len(frames))
    prev = None
    for i, f in enumerate(frames):
        sel = (arrays["stamp_ns"] == f) & has
        pts = arrays["xyz"][sel]
        per_frame_all.append(pts)
        per_frame_target.append(pts[arrays["class_id"][sel] == target_class])
        counts[i] = len(pts)
        if prev is not None and len(pts) and len(prev):
            motion[i] = float(np.median(_nearest(prev, pts)))
        prev = pts
    for tip in tips:
        cols.append(np.array([_nearest(per_frame_all[frame_of[k]], tip[k:k + 1])[0] for k in range(len(st))]) if len(frames) else np.full(len(st), 2.0))
        cols.append(np.array([_nearest(per_frame_target[frame_of[k]], tip[k:k + 1])[0] for k in range(len(st))]) if len(frames) else np.full(len(st), 2.0))
    cols += [motion[frame_of] if len(frames) else np.zeros(len(st)), counts[frame_of] / 10.0 if len(frames) else np.zeros(len(st))]
    return np.nan_to_num(np.stack(cols, axis=1).astype(np.float32), nan=2.0, posinf=2.0, neginf=0.0)


def with_class(x: np.ndarray, target_class: str, classes: tuple[str, ...]) -> np.ndarray:
    """``x`` with the class feature: the target class's rank in ``classes`` (1..n) over n; 0 for a class not in it."""
    klass = (classes.index(target_class) + 1) / len(classes) if target_class in classes else 0.0
    return np.concatenate([x, np.full((len(x), 1), klass, np.float32)], axis=1)


def _net() -> Any:
    import torch

    torch.manual_seed(0)
    return torch.nn.Sequential(
        torch.nn.Conv1d(FEATURES, 64, 5, padding=2), torch.nn.ReLU(),
        torch.nn.Conv1d(64, 64, 5, padding=2), torch.nn.ReLU(),
        torch.nn.Conv1d(64, 2, 1), torch.nn.Sigmoid(),
    )


def _labels(n: int, index: int, width: int = 2) -> np.ndarray:
    y = np.zeros(n, np.float32)
    y[max(index - width, 0):index + width + 1] = 1.0
    return y


def train(sequences: list[Sequence], epochs: int = 300, seed: int = 0) -> Any:
    """The trained network (BSN's TEM loss: weighted binary cross-entropy on boundary regions)."""
    import torch

    if not sequences:
        raise UsageError("foa eval-train: no training recording with a truth sidecar")
    torch.manual_seed(seed)
    torch.set_num_threads(2)
    net = _net()
    opt = torch.optim.Adam(net.parameters(), lr=2e-3)
    data = []
    for s in sequences:
        x = torch.from_numpy(s.x.T[None])
        y = torch.from_numpy(np.stack([_labels(len(s.x), s.start or 0), _labels(len(s.x), s.end or 0)])[None])
        data.append((x, y))
    rng = np.random.default_rng(seed)
    for _ in range(epochs):
        for k in rng.permutation(len(data)):
            x, y = data[k]
            p = net(x).clamp(1e-6, 1 - 1e-6)
            pos = y.sum() / y.numel()
            w = torch.where(y > 0, 0.5 / pos.clamp(min=1e-3), 0.5 / (1 - pos).clamp(min=1e-3))
            loss = -(w * (y * p.log() + (1 - y) * (1 - p).log())).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
    return net


def save(model: Model, path: Path) -> None:
    import io

    import torch

    from foa_cli import artifacts

    buf = io.BytesIO()
    torch.save({"schema": SCHEMA, "features": FEATURES, "classes": list(model.classes), "state": model.net.state_dict()}, buf)
    artifacts.write_atomic(path, buf.getvalue())


def load(path: Path) -> Model:
    import torch

    try:
        blob = torch.load(path, map_location="cpu", weights_only=True)
    except FileNotFoundError:
        raise ArtifactError(f"{path}: no BSN model; train one with `foa eval-train TRAIN/ -o {path}`") from None
    if blob.get("schema") != SCHEMA or blob.get("features") != FEATURES:
        raise ArtifactError(f"{path}: not a BSN model of this foa ({blob.get('schema')}); retrain it with foa eval-train")
    net = _net()
    net.load_state_dict(blob["state"])
    net.eval()
    return Model(net, tuple(blob["classes"]))


def predict(net: Any, seq: Sequence) -> tuple[int, int]:
    """Stamps (ns) of the most probable start, and of the most probable end after it."""
    import torch

    with torch.no_grad():
        p = net(torch.from_numpy(seq.x.T[None]))[0].numpy()
    start = int(np.argmax(p[0]))
    end = start + int(np.argmax(p[1][start:])) if start < len(p[1]) else start
    return int(seq.stamps_ns[start]), int(seq.stamps_ns[end])
