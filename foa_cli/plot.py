"""``foa plot``: figures like the paper's Fig. 3 and Fig. 4, and the frames at grasp and release."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from foa_cli import artifacts  # noqa: E402
from foa_cli.config import Config  # noqa: E402
from foa_cli.geometry import apply, invert  # noqa: E402
from foa_cli.recording.reader import Recording  # noqa: E402
from foa_cli.stages.detect.events import counted_frames, existence_window, hidden_ends, places, smooth_existence  # noqa: E402
from foa_cli.stages.detect.locations import locations  # noqa: E402


def _save(fig: Any, path: Path) -> None:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, metadata={"Software": None})
    plt.close(fig)
    artifacts.write_atomic(path, buf.getvalue())


def positions_figure(sel: dict[str, Any], doc: dict[str, Any], path: Path, voxel: float) -> None:
    """Fig. 3: every detected position (grey, by class) against the target's (black), top view and side view."""
    xyz, target = sel["xyz"], sel["target_mask"]
    ok = np.all(np.isfinite(xyz), axis=1) & sel.get("kept", np.ones(len(xyz), bool))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8))
    for ax, (i, j, label) in zip(axes, ((0, 1, "y"), (0, 2, "z"))):
        for klass in sorted(set(sel["class_id"][ok & ~target].tolist())):
            m = ok & ~target & (sel["class_id"] == klass)
            ax.scatter(xyz[m, i], xyz[m, j], s=6, alpha=0.45, label=klass)
        ax.scatter(xyz[ok & target, i], xyz[ok & target, j], s=10, c="black", label=f"target: {doc['target_class']}")
        lo = np.floor(np.nanmin(xyz[ok][:, [i, j]], axis=0) / voxel) * voxel if ok.any() else np.zeros(2)
        hi = np.ceil(np.nanmax(xyz[ok][:, [i, j]], axis=0) / voxel) * voxel if ok.any() else np.ones(2)
        ax.set_xticks(np.arange(lo[0], hi[0] + voxel / 2, voxel), minor=True)
        ax.set_yticks(np.arange(lo[1], hi[1] + voxel / 2, voxel), minor=True)
        ax.grid(which="minor", alpha=0.3)
        ax.set_xlabel("x (m)")
        ax.set_ylabel(f"{label} (m)")
        ax.set_aspect("equal", adjustable="datalim")
    axes[0].legend(fontsize=7, loc="best")
    fig.suptitle(f"{doc['recording']}: detected positions and the target-object-location FoA ({doc['frame']})")
    fig.tight_layout()
    _save(fig, path)


def timing_figure(rec: Recording, cfg: Config, sel: dict[str, Any], det: dict[str, Any], path: Path) -> None:
    """Fig. 4: hand-target distance and the target's existence probability at the grasp and release voxels."""
    skeleton = rec.skeleton()
    frames = sel["frame_stamp_ns"]
    steps = len(sel["step_mask"]) if "step_mask" in sel else 1
    window = existence_window(frames, cfg.detect, steps)  # each manipulation's share, as detect smooths it
    fig, axes = plt.subplots(2, 2, figsize=(11, 6), sharex=True)
    for col, key in enumerate(("grasp", "release")):
        event = det[key]
        if event is None:
            continue
        joint = cfg.recording.handtip_left if event["hand"] == "left" else cfg.recording.handtip_right
        dist = np.linalg.norm(skeleton.joint(joint) - rec.env_position(event["position"]), axis=1)
        axes[0, col].plot(rec.t(skeleton.stamps_ns), dist, lw=1)
        target = sel["target_mask"]
        hit = (sel["occ_det"][:, None] == np.flatnonzero(target)[None, :]).any(axis=1) & np.all(sel["occ_voxel"] == event["voxel"], axis=1)
        loc = locations(sel, target, cfg.select.measure.voxel_size_m, cfg.detect)
        hidden = hidden_ends(loc, skeleton.stamps_ns, {"left": skeleton.joint(cfg.recording.handtip_left),
                                                       "right": skeleton.joint(cfg.recording.handtip_right)}, cfg.detect)
        shown, weights = counted_frames(frames, sel["stamp_ns"][target], cfg.detect, hidden)  # as detect measures it
        placed = places(loc, cfg.detect) if event.get("existence_in") == "place" else []
        if placed:  # measured at a place: detect's own, the one nearest the event
            where = rec.env_position(event["position"])
            dets, _ = min(placed, key=lambda p: float(np.linalg.norm(p[1] - where)))
            seen = np.isin(shown, loc.det_stamp_ns[dets])
        else:
            seen = np.isin(shown, sel["stamp_ns"][sel["occ_det"][hit]])
        axes[1, col].plot(rec.t(shown), smooth_existence(seen.astype(float), shown, window, weights), lw=1)
        axes[1, col].axhline(cfg.detect.existence_threshold, color="grey", lw=0.8)
        for ax in axes[:, col]:
            ax.axvline(event["t"], color="red", ls="--")
        axes[0, col].set_title(f"{key}: {event['hand']} hand, {event.get('existence_in', 'voxel')} {event['voxel']}, t = {event['t']:.2f} s")
    axes[0, 0].set_ylabel("hand-target distance (m)")
    axes[1, 0].set_ylabel("existence probability")
    for ax in axes[1]:
        ax.set_xlabel("t (s)")
    fig.tight_layout()
    _save(fig, path)


def frames_figure(rec: Recording, cfg: Config, sel: dict[str, Any], det: dict[str, Any], path: Path) -> None:
    """The colour frames at grasp and release, with the target's boxes and both hand tips drawn."""
    wanted = {k: det[k]["stamp_ns"] for k in ("grasp", "release") if det[k]}
    best: dict[str, Any] = {}
    for frame in rec.frames():
        for key, stamp in wanted.items():
            if key not in best or abs(frame.stamp_ns - stamp) < abs(best[key].stamp_ns - stamp):
                best[key] = frame
    skeleton = rec.skeleton()
    gap = int(cfg.recording.skeleton_max_gap_s * 1e9)
    panels = []
    for key in ("grasp", "release"):
        if key not in best:
            continue
        frame = best[key]
        img = frame.colour.copy()
        boxes = sel["box"][(sel["stamp_ns"] == frame.stamp_ns) & sel["target_mask"]]
        for cx, cy, w, h in boxes:
            cv2.rectangle(img, (int(cx - w / 2), int(cy - h / 2)), (int(cx + w / 2), int(cy + h / 2)), (0, 255, 0), 2)
        cam_T_env = invert(rec.camera_pose(frame))
        for joint, colour in ((cfg.recording.handtip_left, (255, 0, 0)), (cfg.recording.handtip_right, (0, 0, 255))):
            p = skeleton.sample(joint, np.array([frame.stamp_ns]), gap)
            if np.all(np.isfinite(p)):
                u, v = rec.camera.project(apply(cam_T_env, p))[0]
                if np.isfinite(u) and np.isfinite(v):
                    cv2.circle(img, (int(u), int(v)), max(4, img.shape[1] // 120), colour, -1)
        cv2.putText(img, f"{key} t={rec.t(frame.stamp_ns):.2f} s", (8, 24), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (255, 255, 255), 2)
        panels.append(img)
    if panels:
        ok, png = cv2.imencode(".png", np.concatenate(panels, axis=1))
        artifacts.write_atomic(path, png.tobytes())


def plot(rec: Recording, cfg: Config, folder: Path) -> list[Path]:
    """Every figure of one recording's artifacts in ``folder``; the PNG paths."""
    sel = artifacts.read_npz(folder / artifacts.SELECT_NPZ, artifacts.SELECT_SCHEMA)
    sel_doc = artifacts.read_json(folder / artifacts.SELECT_JSON, artifacts.SELECT_SCHEMA)
    det = artifacts.read_json(folder / artifacts.DETECT_JSON, artifacts.DETECT_SCHEMA)
    paths = [folder / "fig3_positions.png", folder / "fig4_grasp_release.png", folder / "frames_grasp_release.png"]
    positions_figure(sel, sel_doc, paths[0], cfg.select.measure.voxel_size_m)
    timing_figure(rec, cfg, sel, det, paths[1])
    frames_figure(rec, cfg, sel, det, paths[2])
    return [p for p in paths if p.exists()]
