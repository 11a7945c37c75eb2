"""What every model's calibration on a set of frames starts from, computed once.

:class:`Seeds` holds the robust EUCM fit of each set of frames of one set
of observations (the frames of a calibration, and the training frames of
each cross-validation fold); :func:`model_fit` fits any model from it
(steps 2 and 3 of :mod:`conica.calib.calibrate`). Both the single-model
calibration and the comparison (:mod:`conica.calib.compare`) use them, so
the initial approximation and the EUCM fits are shared.

:func:`common_fits` fits several models on one set of corners, for the
comparison: the seed's inliers on the frames it used. Each model is solved
by least squares on exactly those corners (no rejection of its own, so no
model can look better by discarding its misfits), from its start and, where
it contains another compared model (:data:`CONTAINS`), also from that
model's solution; the better fit is kept, so a model never fits worse than
one it contains.
"""

from __future__ import annotations

from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from .. import _core
from ..bow import board_labels, boards_not_determined, flat_bow, held_flat, is_multiboard, target_can_bow
from ..errors import CalibrationError, InputError
from ..models import CameraModel, model_class
from .fit import Fit, least_squares, robust_fit
from .initial import fit_model, initial_eucm, max_observed_angle
from .observations import Observations

__all__ = ["Fixed", "fixed_parameters", "Seeds", "model_fit", "common_fits", "observable_fit", "undetermined",
           "CONTAINS", "COMMON_MAX_ITERATIONS"]

#: Parameters held fixed: a list for the calibrated model, or a mapping of model name to list.
Fixed = Union[None, Sequence[str], Mapping[str, Sequence[str]]]

#: Models that hold another as a special case, with the larger model's
#: parameters for the smaller's: EUCM is UCM at beta = 1 (paper section III,
#: ``conica._core.eucm_from_ucm``), UCM-D is UCM with no distortion (eq. 7 with
#: k1..k5 = 0), EUCMT is EUCM with no tilt (t1 = t2 = 0). A fact about the
#: models, kept here until the registry has it.
CONTAINS: Dict[str, Dict[str, Callable[[np.ndarray], np.ndarray]]] = {
    "eucm": {"ucm": lambda p: np.asarray(_core.eucm_from_ucm(np.ascontiguousarray(p, dtype=np.float64)))},
    "ucmd": {"ucm": lambda p: np.concatenate([p, np.zeros(5)])},
    "eucmt": {"eucm": lambda p: np.concatenate([p, np.zeros(2)])},
}
#: Ceres iterations of a model's least-squares fit on the common corners from
#: its start: UCM-D took 53-84 on the real image sets, the others at most 11
#: (a robust fit gives each of its rounds 100).
COMMON_MAX_ITERATIONS = 300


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
    and shared by every model and cross-validation fold that solves on it.

    With ``bow`` (the default) the board's bow (each board's, on a
    multi-board target) is solved with the seed and, from it, with every
    model (:mod:`conica.bow`); where the seed's views do not determine a
    board's bow (:func:`~conica.bow.boards_not_determined`), the seed is
    solved again with that board held flat, and its ``bow_held`` says why
    (``boards_held`` per board)."""

    def __init__(self, obs: Observations, fixed_eucm: Sequence[str] = (), bow: bool = True) -> None:
        self.obs, self.fixed_eucm = obs, tuple(fixed_eucm)
        self.bow = bow and target_can_bow(obs.board)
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
            bow = flat_bow(sub.board) if self.bow else None
            if key == everything:
                init = initial_eucm(sub)
                camera, poses = init.camera, init.poses
            else:
                full = self.get(everything)
                camera, poses = full.camera, full.poses[list(key)]
                bow = full.bow
            fit = robust_fit(camera, poses, sub, fixed=self.fixed_eucm, bow=bow)
            held = {} if fit.bow is None else boards_not_determined(sub.board, fit.bow, fit.bow_covariance,
                                                                    fit.covariance_message)
            if held:
                fit = robust_fit(camera, poses, sub, fixed=self.fixed_eucm, bow=held_flat(fit.bow, held))
                if is_multiboard(sub.board):
                    labels = board_labels(sub.board)
                    fit.boards_held = held
                    fit.bow_held = "; ".join(f"{labels[k]} held flat: {why}" for k, why in held.items())
                else:
                    fit.bow_held = held[0]
            self._fits[key] = fit
        return self._fits[key]


def undetermined(fit: Fit, fixed: Sequence[str]) -> Dict[str, str]:
    """The parameters of the fit's model that it holds when unobservable
    (``held_if_unobservable``), free here, that ``fit`` does not determine,
    with why: its solve did not converge, its Jacobian is rank deficient, or
    a parameter's standard deviation exceeds its value (the views do not
    tell it from zero)."""
    camera = fit.camera
    names = [n for n in type(camera).held_if_unobservable if n not in fixed]
    if not names:
        return {}
    if not fit.converged:
        return {n: f"the solve did not converge in {fit.iterations} iterations ({n} reached "
                   f"{camera.params_dict()[n]:.4g})" for n in names}
    if fit.covariance is None:
        return {n: fit.covariance_message for n in names} if "rank deficient" in fit.covariance_message else {}
    out = {}
    for n in names:
        i = camera.param_names.index(n)
        value, sd = float(camera.params[i]), float(np.sqrt(max(fit.covariance[i, i], 0.0)))
        if sd > abs(value):
            out[n] = f"{n} = {value:.4g} +- {sd:.3g}: these views do not determine it"
    return out


def observable_fit(solve: Callable[[CameraModel, Tuple[str, ...]], Fit], start: CameraModel,
                   fixed: Tuple[str, ...]) -> Fit:
    """``solve(start, fixed)``, or where that fit leaves parameters of the
    model's ``held_if_unobservable`` undetermined (:func:`undetermined`),
    ``solve`` again with them also held at their values in ``start``; the
    refit's ``held`` says which and why. The trade-off behind it is in the
    model's header (UCM-D: xi against the focal length and k1 over a narrow
    field)."""
    fit = solve(start, fixed)
    why = undetermined(fit, fixed)
    if not why:
        return fit
    refit = solve(start, fixed + tuple(why))
    values = start.params_dict()
    refit.held = {n: f"held at {values[n]:.6g}, its start: {reason}" for n, reason in why.items()}
    return refit


def model_fit(model: str, seeds: Seeds, frames: Sequence[int], fixed: Tuple[str, ...]) -> Fit:
    """The converged fit of ``model`` on the frames at ``frames`` from their
    EUCM seed (steps 2-3 of the module text); raises CalibrationError."""
    sub = seeds.subset(frames)
    try:
        seed = seeds.get(frames)
        if model == "eucm":
            fit = seed
        else:
            start = _start(model, seed, sub, fixed)
            fit = observable_fit(lambda camera, held: robust_fit(camera, seed.poses, sub, fixed=held,
                                                                 inliers=seed.status == 0, bow=seed.bow),
                                 start, fixed)
            fit.frame_rejected = [own or eucm for own, eucm in zip(fit.frame_rejected, seed.frame_rejected)]
    except ValueError as e:  # CalibrationError, or the solver's or a model's refusal of the data
        raise CalibrationError(f"the {model} calibration failed: {e}") from None
    if not fit.converged:
        raise CalibrationError(f"the {model} solve did not converge after {fit.iterations} iterations "
                               f"({fit.message}); no camera written")
    return fit


def _start(model: str, seed: Fit, sub: Observations, fixed: Tuple[str, ...]) -> CameraModel:
    """``model``'s camera fitted to the seed's over the angles the corners cover."""
    angle = max_observed_angle(seed.camera, sub) or np.pi / 2
    return fit_model(model, seed.camera, angle, fixed=fixed)


def _smaller_first(models: Sequence[str]) -> List[str]:
    """``models`` ordered so that a model comes after those it contains."""
    order: List[str] = []

    def visit(model: str) -> None:
        if model not in order:
            for smaller in CONTAINS.get(model, {}):
                if smaller in models:
                    visit(smaller)
            order.append(model)

    for model in models:
        visit(model)
    return order


def common_fits(seeds: Seeds, models: Sequence[str], frames: Sequence[int],
                fixed: Mapping[str, Tuple[str, ...]]) -> Dict[str, Union[Fit, CalibrationError]]:
    """Each of ``models`` fitted on the common corners of the frames at
    ``frames`` (the module text): the inliers of their EUCM seed, which is
    EUCM's own fit on them. ``fixed`` maps every model to its fixed
    parameters. A model that cannot be fitted on them (a start from which
    some do not project, a solve that does not converge) gets the
    CalibrationError saying why. Raises CalibrationError where the seed fails."""
    sub = seeds.subset(frames)
    seed = seeds.get(frames)
    common = seed.status == 0

    def sum_of_squares(fit: Fit) -> float:
        value = float(np.sum(fit.residuals[common] ** 2))
        return value if np.isfinite(value) else np.inf

    fits: Dict[str, Union[Fit, CalibrationError]] = {}
    for model in _smaller_first(models):
        held = fixed[model]
        problems: List[str] = []
        found: List[Fit]
        starts: List[Tuple[str, CameraModel, np.ndarray]]
        if model == "eucm":
            own, found, starts = seed.camera, [seed], []
        else:
            try:
                own = _start(model, seed, sub, held)
            except ValueError as e:  # a model's refusal of the start
                fits[model] = CalibrationError(f"the {model} fit on the common corners failed: {e}")
                continue
            found, starts = [], [("its start", own, seed.poses)]
        for smaller, convert in CONTAINS.get(model, {}).items():
            inner = fits.get(smaller)
            if not isinstance(inner, Fit):
                continue
            params = convert(inner.camera.params)
            # Only where the fixed parameters keep their values is the
            # smaller model's solution one of this model's cameras.
            if all(params[i] == own.params[i] for i, n in enumerate(own.param_names) if n in held):
                starts.append((f"{smaller}'s solution", type(own).from_params(params, size=own.size), inner.poses))
        for where, camera, poses in starts:
            def solve(camera: CameraModel, fixed_now: Tuple[str, ...], poses: np.ndarray = poses) -> Fit:
                return least_squares(camera, poses, sub, common, seed, fixed=fixed_now,
                                     max_iterations=COMMON_MAX_ITERATIONS, bow=seed.bow)
            try:
                fit = observable_fit(solve, camera, held)
            except ValueError as e:  # corners that do not project from this start
                problems.append(f"from {where}: {e}")
                continue
            if fit.converged:
                found.append(fit)
            else:
                problems.append(f"from {where}: the solve did not converge in {fit.iterations} iterations")
        if found:
            fits[model] = min(found, key=sum_of_squares)
        else:
            fits[model] = CalibrationError(f"the {model} fit on the common corners failed: " + "; ".join(problems))
    return fits
