"""What every model's calibration on a set of frames starts from, computed once.

:class:`Seeds` holds the robust EUCM fit of each set of frames of one set
of observations (the frames of a calibration, and the training frames of
each cross-validation fold); :func:`model_fit` fits any model from it
(steps 2 and 3 of :mod:`conica.calib.calibrate`). Both the single-model
calibration and the comparison (:mod:`conica.calib.compare`) use them, so
the initial approximation and the EUCM fits are shared.
"""

from __future__ import annotations

from typing import Dict, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ..errors import CalibrationError, InputError
from ..models import model_class
from .fit import Fit, robust_fit
from .initial import fit_model, initial_eucm, max_observed_angle
from .observations import Observations

__all__ = ["Fixed", "fixed_parameters", "Seeds", "model_fit"]

#: Parameters held fixed: a list for the calibrated model, or a mapping of model name to list.
Fixed = Union[None, Sequence[str], Mapping[str, Sequence[str]]]


def fixed_parameters(model: str, fixed: Fixed = None, calibrated: Optional[str] = None) -> Tuple[str, ...]:
    """The parameters ``model`` holds fixed: from ``fixed`` (a mapping by
    model, or a list for the ``calibrated`` model), else the model's default
    (its header's kDefaultFixed)."""
    cls = model_class(model)
    if isinstance(fixed, Mapping):
        names = fixed.get(model)
    elif fixed is not None and model == calibrated:
        names = fixed
    else:
        names = None
    names = tuple(cls.default_fixed) if names is None else tuple(names)
    unknown = [n for n in names if n not in cls.param_names]
    if unknown:
        raise InputError(f"cannot fix {', '.join(unknown)}: not parameters of {model} ({' '.join(cls.param_names)})")
    return names


class Seeds:
    """The robust EUCM fit of each set of frames of ``obs``, computed once
    and shared by every model and cross-validation fold that solves on it."""

    def __init__(self, obs: Observations, fixed_eucm: Sequence[str] = ()) -> None:
        self.obs, self.fixed_eucm = obs, tuple(fixed_eucm)
        self._subsets: Dict[Tuple[int, ...], Observations] = {tuple(range(len(obs.frames))): obs}
        self._fits: Dict[Tuple[int, ...], Fit] = {}

    def subset(self, frames: Sequence[int]) -> Observations:
        """The observations of the frames at ``frames`` (indices into obs.frames)."""
        key = tuple(int(k) for k in frames)
        if key not in self._subsets:
            self._subsets[key] = self.obs.subset(key)
        return self._subsets[key]

    def get(self, frames: Sequence[int]) -> Fit:
        """The EUCM fit of the frames at ``frames``: for all of them from the
        initial approximation, for a subset (a cross-validation fold's
        training frames) from the fit of all, its camera and those frames'
        poses (the same optimum, reached in fewer iterations)."""
        key = tuple(int(k) for k in frames)
        if key not in self._fits:
            sub = self.subset(key)
            everything = tuple(range(len(self.obs.frames)))
            if key == everything:
                init = initial_eucm(sub)
                camera, poses = init.camera, init.poses
            else:
                full = self.get(everything)
                camera, poses = full.camera, full.poses[list(key)]
            self._fits[key] = robust_fit(camera, poses, sub, fixed=self.fixed_eucm)
        return self._fits[key]


def model_fit(model: str, seeds: Seeds, frames: Sequence[int], fixed: Tuple[str, ...]) -> Fit:
    """The converged fit of ``model`` on the frames at ``frames`` from their
    EUCM seed (steps 2-3 of the module text); raises CalibrationError."""
    sub = seeds.subset(frames)
    try:
        seed = seeds.get(frames)
        if model == "eucm":
            fit = seed
        else:
            angle = max_observed_angle(seed.camera, sub) or np.pi / 2
            start = fit_model(model, seed.camera, angle, fixed=fixed)
            fit = robust_fit(start, seed.poses, sub, fixed=fixed, inliers=seed.status == 0)
            fit.frame_rejected = [own or eucm for own, eucm in zip(fit.frame_rejected, seed.frame_rejected)]
    except ValueError as e:  # CalibrationError, or the solver's or a model's refusal of the data
        raise CalibrationError(f"the {model} calibration failed: {e}") from None
    if not fit.converged:
        raise CalibrationError(f"the {model} solve did not converge after {fit.iterations} iterations "
                               f"({fit.message}); no camera written")
    return fit


