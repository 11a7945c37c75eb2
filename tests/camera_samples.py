"""The test fixtures of every registered model, from ``tests/fixtures/models.json``
(the one fixture file of both test suites; cpp/tests/fixtures.hpp reads it for
C++): sample cameras, out-of-domain parameter values, the cameras the solver
tests calibrate, and golden values. Each value's source is written beside it
in the file.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Tuple

import conica

FIXTURE_FILE = Path(__file__).resolve().parent / "fixtures" / "models.json"
FIXTURES = json.loads(FIXTURE_FILE.read_text())
#: The fixture entries by model name (tests check that they match conica.MODELS).
MODEL_FIXTURES: Dict[str, dict] = FIXTURES["models"]


@dataclass(frozen=True)
class Sample:
    """A named camera for the tests: its model, keyword parameters and image
    size, and whether the model projects rays more than 90 deg from the
    optical axis (so round trips must include some)."""

    model: str
    params: Dict[str, float]
    size: Tuple[int, int]
    past_90: bool

    def camera(self) -> conica.CameraModel:
        return conica.MODELS[self.model](**self.params, size=self.size)


def _named(model: str, values, where: str) -> Dict[str, float]:
    names = conica.MODELS[model].param_names
    if len(values) != len(names):
        raise ValueError(f"{FIXTURE_FILE}: {where} has {len(values)} parameters, {model} takes {len(names)}")
    return dict(zip(names, (float(v) for v in values)))


#: Every sample of every registered model, by id ``MODEL-NAME`` (e.g. ``eucm-fe185``).
SAMPLES: Dict[str, Sample] = {
    f"{model}-{s['name']}": Sample(model, _named(model, s["params"], f"{model} sample {s['name']}"),
                                   tuple(s["size"]), s["past_90"])
    for model, entry in MODEL_FIXTURES.items() if model in conica.MODELS
    for s in entry["samples"]
}


def samples_of(model: str) -> Dict[str, Sample]:
    """The samples of one model, by id."""
    return {k: s for k, s in SAMPLES.items() if s.model == model}


#: (parameter, value outside the domain) that every model rejects ...
COMMON_OUT_OF_DOMAIN: List[Tuple[str, float]] = [(c["param"], c["value"]) for c in FIXTURES["common_out_of_domain"]]
#: ... and those of each model, each set into the model's first sample.
OUT_OF_DOMAIN: Dict[str, List[Tuple[str, float]]] = {
    model: [(c["param"], c["value"]) for c in entry["out_of_domain"]] for model, entry in MODEL_FIXTURES.items()
}


@dataclass(frozen=True)
class SolverCamera:
    """The camera a solver test calibrates."""

    truth: Tuple[float, ...]
    size: Tuple[int, int]
    fixed: Tuple[str, ...]  #: held at the truth
    start: Tuple[float, ...]  #: the perturbed start of the solve


SOLVER_CAMERAS: Dict[str, SolverCamera] = {
    model: SolverCamera(tuple(c["truth"]), tuple(c["size"]), tuple(c["fixed"]), tuple(c["start"]))
    for model, entry in MODEL_FIXTURES.items() for c in [entry["solver"]]
}


@dataclass(frozen=True)
class Golden:
    """A point ``X`` and its pixel ``uv`` derived by hand (``provenance``)."""

    model: str
    name: str
    params: Tuple[float, ...]
    X: Tuple[float, float, float]
    uv: Tuple[float, float]
    provenance: Tuple[str, ...]


#: Every golden value, by id ``MODEL-NAME``.
GOLDEN: Dict[str, Golden] = {
    f"{model}-{g['name']}": Golden(model, g["name"], tuple(g["params"]), tuple(g["X"]), tuple(g["uv"]),
                                   tuple(g["provenance"]))
    for model, entry in MODEL_FIXTURES.items() for g in entry["golden"]
}
