"""A TF buffer: static transforms, and dynamic ones looked up at a stamp."""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field

import numpy as np

from foa_cli.geometry import Array, invert, make_transform, slerp


@dataclass
class _Edge:
    """parent <- child samples: stamps (ns) with translation and quaternion."""

    static: bool
    stamps: list[int] = field(default_factory=list)
    translations: list[Array] = field(default_factory=list)
    quats: list[Array] = field(default_factory=list)

    def add(self, stamp: int, translation: Array, quat: Array) -> None:
        if self.static:
            self.stamps, self.translations, self.quats = [stamp], [translation], [quat]
            return
        i = bisect.bisect_right(self.stamps, stamp)
        self.stamps.insert(i, stamp)
        self.translations.insert(i, translation)
        self.quats.insert(i, quat)

    def at(self, stamp: int) -> Array:
        """parent_T_child at ``stamp``: interpolated, clamped at the ends."""
        if self.static or len(self.stamps) == 1:
            return make_transform(self.translations[0], self.quats[0])
        i = bisect.bisect_left(self.stamps, stamp)
        if i <= 0:
            return make_transform(self.translations[0], self.quats[0])
        if i >= len(self.stamps):
            return make_transform(self.translations[-1], self.quats[-1])
        t0, t1 = self.stamps[i - 1], self.stamps[i]
        a = 0.0 if t1 == t0 else (stamp - t0) / (t1 - t0)
        trans = (1 - a) * self.translations[i - 1] + a * self.translations[i]
        return make_transform(trans, slerp(self.quats[i - 1], self.quats[i], a))


class TfBuffer:
    """The TF tree of a recording. Frames are names; transforms 4x4 (m)."""

    def __init__(self) -> None:
        self._edges: dict[str, tuple[str, _Edge]] = {}

    def add(self, parent: str, child: str, stamp: int, translation: Array, quat: Array, static: bool) -> None:
        """Record parent_T_child at ``stamp`` (ns)."""
        parent, child = parent.lstrip("/"), child.lstrip("/")
        if not parent or not child or parent == child:
            return
        if not (np.all(np.isfinite(translation)) and np.all(np.isfinite(quat)) and np.linalg.norm(quat) > 1e-9):
            return
        entry = self._edges.get(child)
        if entry is None or entry[0] != parent or entry[1].static != static:
            entry = (parent, _Edge(static))
            self._edges[child] = entry
        entry[1].add(stamp, np.asarray(translation, float), np.asarray(quat, float))

    @property
    def frames(self) -> set[str]:
        """Every frame named in the tree."""
        names = set(self._edges)
        names.update(parent for parent, _ in self._edges.values())
        return names

    def _chain(self, frame: str) -> list[str]:
        chain = [frame]
        while chain[-1] in self._edges and len(chain) <= len(self._edges) + 1:
            chain.append(self._edges[chain[-1]][0])
        return chain

    def can_transform(self, target: str, source: str) -> bool:
        """True when both frames hang in one tree (or are the same frame)."""
        target, source = target.lstrip("/"), source.lstrip("/")
        return target == source or bool(set(self._chain(target)) & set(self._chain(source)))

    def _root_T(self, chain: list[str], stamp: int) -> Array:
        out = np.eye(4)
        for frame in chain[:-1]:
            out = self._edges[frame][1].at(stamp) @ out
        return out

    def lookup(self, target: str, source: str, stamp: int) -> Array:
        """target_T_source at ``stamp``; KeyError when not connected."""
        target, source = target.lstrip("/"), source.lstrip("/")
        if target == source:
            return np.eye(4)
        up_s, up_t = self._chain(source), self._chain(target)
        common = next((f for f in up_s if f in up_t), None)
        if common is None:
            raise KeyError(f"no TF path from {source} to {target}")
        s_chain = up_s[: up_s.index(common) + 1]
        t_chain = up_t[: up_t.index(common) + 1]
        return invert(self._root_T(t_chain, stamp)) @ self._root_T(s_chain, stamp)

    def is_static_path(self, target: str, source: str) -> bool:
        """True when every edge between the frames is static."""
        target, source = target.lstrip("/"), source.lstrip("/")
        frames = set(self._chain(source)) ^ set(self._chain(target))
        return all(self._edges[f][1].static for f in frames if f in self._edges)
