"""A recording on disk: its files (an .mcap file, or a rosbag2 folder's), its name, its fingerprint, and finding recordings."""

from __future__ import annotations

import hashlib
from pathlib import Path

import yaml

from foa_cli.errors import RecordingError


def recording_files(path: Path) -> list[Path]:
    """The MCAP files of a recording: the file itself, or a rosbag2 folder's."""
    if not path.is_dir():
        return [path]
    meta = path / "metadata.yaml"
    if not meta.exists():
        raise RecordingError(f"{path}: a folder without metadata.yaml is no rosbag2 recording")
    try:
        info = yaml.safe_load(meta.read_text()) or {}
        rel = info["rosbag2_bagfile_information"].get("relative_file_paths") or []
    except (yaml.YAMLError, KeyError, TypeError, AttributeError) as err:
        raise RecordingError(f"{meta}: not a rosbag2 metadata file ({err})") from err
    files = [path / Path(r).name for r in rel if str(r).endswith(".mcap")]
    files = files or sorted(path.glob("*.mcap"))
    if not files:
        raise RecordingError(f"{path}: the rosbag2 folder lists no .mcap file")
    return files


def find_recordings(root: Path) -> list[Path]:
    """Every recording under ``root``: rosbag2 folders, and .mcap files outside them, sorted."""
    bags = sorted(p.parent for p in root.rglob("metadata.yaml"))
    files = sorted(p for p in root.rglob("*.mcap") if not any(b in p.parents for b in bags))
    return sorted(bags + files)


def recording_name(path: Path) -> str:
    """The name artifacts are stored under: the file stem or the folder name."""
    return path.name if path.is_dir() else path.stem


FULL_HASH_BYTES = 512 << 20  # files up to this size are fingerprinted by their whole content


FINGERPRINT_BLOCKS = 64  # blocks of 64 KiB sampled from a larger file, besides its head and its last MiB


_FINGERPRINTS: dict[tuple[str, int, int, int], str] = {}


def file_fingerprint(f: Path) -> str:
    st = f.stat()
    memo = (str(f.resolve()), st.st_size, st.st_mtime_ns, st.st_ino)
    if memo in _FINGERPRINTS:
        return _FINGERPRINTS[memo]
    h = hashlib.sha256(str(st.st_size).encode())
    with f.open("rb") as fh:
        if st.st_size <= FULL_HASH_BYTES:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
        else:
            for k in range(FINGERPRINT_BLOCKS + 1):
                fh.seek(k * (st.st_size - 65536) // FINGERPRINT_BLOCKS)
                h.update(fh.read(65536))
            fh.seek(st.st_size - 1_048_576)
            h.update(fh.read())
    _FINGERPRINTS[memo] = digest = h.hexdigest()
    return digest
