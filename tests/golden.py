"""Golden artifacts of the sample recordings: `make golden` rewrites them on purpose.

    python -m tests.golden          # rewrite tests/golden/
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

from foa_cli.cli import main as foa_main

ROOT = Path(__file__).resolve().parent.parent
GOLDEN = ROOT / "tests" / "golden"
SAMPLES = {  # recording -> extra foa run arguments
    "pick-place-spatial": [],
    "open-temporal": [],
    "pick-place-raw": ["--text", "Pick up the orange and put it down over there."],
    "photo-pick-place": ["--detector", "ssd-coco"],
    "photo-open": ["--detector", "ssd-coco"],
    "sequence-moved": [],  # two steps, after an object the instruction does not name is moved
}
FILES = ("parse.json", "select.json", "detect.json", "task_model.yaml", "foa.lock")


def run_sample(name: str, out: Path) -> int:
    """foa run on one sample into ``out``; the exit code."""
    argv = sys.argv
    sys.argv = ["foa", "run", str(ROOT / "recordings" / f"{name}.mcap"), "-o", str(out), *SAMPLES[name]]
    try:
        foa_main()
    except SystemExit as exc:
        return int(exc.code or 0)
    finally:
        sys.argv = argv
    return 0


def main() -> None:
    tmp = GOLDEN.with_name("golden.tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    for name in SAMPLES:
        code = run_sample(name, tmp / "out")
        if code:
            raise SystemExit(f"foa run failed on {name} (exit {code})")
        (tmp / name).mkdir(parents=True)
        for f in FILES:
            shutil.copy(tmp / "out" / name / f, tmp / name / f)
    shutil.rmtree(tmp / "out")
    shutil.rmtree(GOLDEN, ignore_errors=True)
    tmp.rename(GOLDEN)
    print(f"wrote {GOLDEN}")


if __name__ == "__main__":
    main()
