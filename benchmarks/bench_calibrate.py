"""End-to-end calibration against an earlier commit of conica, in one run.

    python benchmarks/bench_calibrate.py --build-dir BUILD --output FILE [--baseline PYTHON]

Times ``conica calibrate IMAGES --compare ucm,eucm,ucmd,ds,kb4`` (5 folds)
on ``../shared/data/ocamcalib/urban_fisheye1`` with the detection cached (a
first run fills the cache; its time is not counted), for this checkout and
for a baseline: the ``conica`` installed in the virtual environment of
PYTHON (default: ``/work/wt-old/.venv/bin/python``, a worktree of the
commit before the calibration redesign, b41abcb). The two alternate,
``ROUNDS`` times each, in fresh processes; the table gives the median and
the spread. It also counts the calls from Python into ``conica._core`` made
by one single-model calibration (``--model eucm`` and ``kb4``, no
comparison), with ``sys.setprofile``.

Writes the Markdown body to FILE; exits 2 when the data or the baseline are missing.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DATA = REPO.parent / "shared" / "data" / "ocamcalib" / "urban_fisheye1"
BOARD = ["--cols", "6", "--rows", "8", "--square", "0.0325"]
COMPARE = ["--compare", "ucm,eucm,ucmd,ds,kb4", "--folds", "5"]
ROUNDS = 5

#: Run inside the measured interpreter: calibrate once and count the calls
#: into conica._core, by wrapping its module-level functions and the three
#: methods of conica.models.CameraModel that each make one call into a model
#: object of conica._core (construction, project, unproject).
COUNT_CALLS = r"""
import json, sys
from pathlib import Path
import conica._core as core
import conica.models as models
from conica.calib.calibrate import calibrate, load_observations
from conica import Checkerboard
obs = load_observations(sorted(Path(sys.argv[1]).glob("*.jpg")), Checkerboard(6, 8, 0.0325), quiet=True)
counts = {}
def counting(name, f):
    def wrapped(*args, **kwargs):
        counts[name] = counts.get(name, 0) + 1
        return f(*args, **kwargs)
    return wrapped
for name, f in list(vars(core).items()):
    if callable(f) and not isinstance(f, type) and not name.startswith("_"):
        setattr(core, name, counting(name, f))
for name in ("_init", "project", "unproject"):
    setattr(models.CameraModel, name, counting("model." + name.strip("_"), getattr(models.CameraModel, name)))
calibrate(obs, model=sys.argv[2])
print(json.dumps({"total": sum(counts.values()), "by_function": counts}))
"""


def _conica(python: str) -> list:
    return [python, "-c", "import sys; from conica.cli import main; sys.exit(main(sys.argv[1:]))"]


def _run(python: str, out: Path, cache: Path) -> float:
    env = dict(os.environ, CONICA_CACHE_DIR=str(cache))
    start = time.perf_counter()
    command = ["calibrate", str(DATA), *BOARD, *COMPARE, "--out", str(out), "--force", "--quiet"]
    subprocess.run(_conica(python) + command,
                   check=True, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - start


def _calls(python: str, model: str, cache: Path) -> dict:
    env = dict(os.environ, CONICA_CACHE_DIR=str(cache))
    text = subprocess.run([python, "-c", COUNT_CALLS, str(DATA), model], check=True, env=env, capture_output=True,
                          text=True).stdout
    return json.loads(text)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build-dir", help="unused: this benchmark times the installed packages")
    ap.add_argument("--output", required=True)
    ap.add_argument("--baseline", default="/work/wt-old/.venv/bin/python")
    args = ap.parse_args()
    if not DATA.is_dir():
        print(f"bench_calibrate: {DATA} is missing", file=sys.stderr)
        return 2
    if not Path(args.baseline).exists():
        print(f"bench_calibrate: no baseline interpreter at {args.baseline}", file=sys.stderr)
        return 2
    current = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp)
        cache = tmp_path / "cache"
        times = {"baseline": [], "current": []}
        for name, python in (("baseline", args.baseline), ("current", current)):
            _run(python, tmp_path / name, cache)  # fills the detection cache
        for _ in range(ROUNDS):
            for name, python in (("baseline", args.baseline), ("current", current)):
                times[name].append(_run(python, tmp_path / name, cache))
        calls = {(name, model): _calls(python, model, cache)
                 for name, python in (("baseline", args.baseline), ("current", current)) for model in ("eucm", "kb4")}
    med = {k: statistics.median(v) for k, v in times.items()}
    lines = [
        f"`conica calibrate urban_fisheye1 --compare ucm,eucm,ucmd,ds,kb4` (15 images, 5 folds, detection cached), "
        f"{ROUNDS} alternating runs each in fresh processes; baseline: `{args.baseline}`.",
        "",
        "| | median s | min s | max s |",
        "|---|---:|---:|---:|",
    ]
    for name in ("baseline", "current"):
        lines.append(f"| {name} | {med[name]:.2f} | {min(times[name]):.2f} | {max(times[name]):.2f} |")
    lines += ["", f"Speed-up: **{med['baseline'] / med['current']:.2f}x** (target: at least 3x).", "",
              "Calls from Python into `conica._core` for one calibration without `--compare`:", "",
              "| model | baseline | current |", "|---|---:|---:|"]
    for model in ("eucm", "kb4"):
        lines.append(f"| {model} | {calls[('baseline', model)]['total']} | {calls[('current', model)]['total']} |")
    lines += ["", "By function (current): " + ", ".join(
        f"{model}: " + ", ".join(f"`{k}` {v}" for k, v in sorted(calls[("current", model)]["by_function"].items()))
        for model in ("eucm", "kb4")) + "."]
    Path(args.output).write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
