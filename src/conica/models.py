"""Camera models over numpy arrays.

Every model registered in the C++ core (``cpp/include/conica/registry.hpp``)
appears here as a class of the same name (``MODELS`` lists them: :class:`EUCM`,
:class:`UCM`, :class:`UCMD`, :class:`DoubleSphere`, :class:`KannalaBrandt4`,
:class:`Pinhole`, ...), with the facts its header declares: parameter names,
bounds, the neutral shape a fit starts from, the parameters a calibration
holds fixed by default, the largest ray angle a fit uses, and how to seed a
fit from a solved EUCM camera. The batch work runs in C++; this module only
checks shapes, allocates the outputs and reshapes them. Conventions (pixel
centres, axes, parameter order, Jacobian layout) are in ``docs/conventions.md``.

Example
-------
>>> import numpy as np, conica
>>> cam = conica.EUCM(fu=400, fv=400, u0=640, v0=480, alpha=0.6, beta=1.1, size=(1280, 960))
>>> uv, valid = cam.project(np.array([[0.0, 0.0, 1.0]]))
>>> uv.tolist(), valid.tolist()
([[640.0, 480.0]], [True])
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Tuple

import numpy as np

from . import _core
from .arrays import as_batch
from .errors import InputError

__all__ = ["CameraModel", "MODELS", "CLOSED_FORM_MODELS", "model_class"] + [c.__name__ for c in _core.models]


class CameraModel:
    """A camera: a model, its parameters and (optionally) its image size.

    Subclasses are generated from the C++ registry; construct them with the
    model's parameters as keywords, e.g. ``EUCM(fu=..., fv=..., u0=..., v0=...,
    alpha=..., beta=..., size=(width, height))``.
    """

    model: str = ""
    model_id: int = 0
    param_names: Tuple[str, ...] = ()
    lower_bounds: Tuple[float, ...] = ()  #: closed bounds for an optimiser, in param order
    upper_bounds: Tuple[float, ...] = ()
    #: the shape parameters (everything after fu fv u0 v0) a fit starts from when nothing is known
    neutral_shape: Tuple[float, ...] = ()
    #: the parameters a calibration holds fixed unless told otherwise
    default_fixed: Tuple[str, ...] = ()
    #: the parameters a calibration holds at their start, in order, when its solve does not converge
    held_if_unobservable: Tuple[str, ...] = ()
    #: the largest ray angle from the axis (radians) a fit to another camera uses; pi: no cap
    max_fit_angle: float = 0.0
    _core_class: Any = None

    def __init__(self, *, size: Optional[Sequence[int]] = None, **params: float) -> None:
        missing = [n for n in self.param_names if n not in params]
        extra = sorted(set(params) - set(self.param_names))
        if missing or extra:
            parts = []
            if missing:
                parts.append("missing " + ", ".join(missing))
            if extra:
                parts.append("unknown " + ", ".join(extra))
            raise TypeError(
                f"{type(self).__name__}: {'; '.join(parts)} (parameters: {' '.join(self.param_names)})"
            )
        values = np.array([float(params[n]) for n in self.param_names], dtype=np.float64)
        self._init(values, size)

    def _init(self, values: np.ndarray, size: Optional[Sequence[int]]) -> None:
        self._impl = self._core_class(values)  # raises ValueError outside the domain
        self._params = values
        self._params.setflags(write=False)
        if size is not None:
            dims = tuple(size)
            if len(dims) != 2 or any(int(d) != d or d <= 0 for d in dims):
                raise ValueError(f"size must be (width, height), two whole numbers > 0, got {dims}")
            self._size: Optional[Tuple[int, int]] = (int(dims[0]), int(dims[1]))
        else:
            self._size = None

    @classmethod
    def from_params(cls, params: Sequence[float], size: Optional[Sequence[int]] = None) -> "CameraModel":
        """The camera with ``params`` in the model's order (``param_names``)."""
        values = np.asarray(params, dtype=np.float64).reshape(-1)
        if values.shape[0] != len(cls.param_names):
            raise ValueError(
                f"{cls.model} takes {len(cls.param_names)} parameters ({' '.join(cls.param_names)}), "
                f"got {values.shape[0]}"
            )
        self = cls.__new__(cls)
        self._init(values.copy(), size)
        return self

    @classmethod
    def seed_from_eucm(cls, eucm_camera: "CameraModel") -> "CameraModel":
        """The start of a fit of this model to a solved EUCM camera (declared in
        the model's C++ header: UCM's xi from alpha, paper section III, say),
        with ``eucm_camera``'s image size."""
        if eucm_camera.model != "eucm":
            raise ValueError(f"seed_from_eucm needs an eucm camera, got {eucm_camera.model}")
        return cls.from_params(cls._core_class.seed_from_eucm(eucm_camera.params), size=eucm_camera.size)

    @classmethod
    def prior_jacobian(cls) -> np.ndarray:
        """``(R, N)`` Jacobian of the linear prior every calibration of this
        model adds to its solve (its C++ header's ``prior_residuals``; the
        splined model's penalty on its correction field), ``(0, N)`` for a
        model without one."""
        n = len(cls.param_names)
        if not hasattr(cls._core_class, "prior_jacobian"):
            return np.zeros((0, n))
        return np.asarray(cls._core_class.prior_jacobian(), dtype=np.float64).reshape(-1, n)

    @property
    def params(self) -> np.ndarray:
        """The parameters in the model's order, as a read-only float64 array."""
        return self._params

    @property
    def size(self) -> Optional[Tuple[int, int]]:
        """``(width, height)`` in pixels, or None where not given."""
        return self._size

    def params_dict(self) -> dict:
        return {n: float(v) for n, v in zip(self.param_names, self._params)}

    def project(self, X: Any, jacobians: bool = False):
        """Pixels of 3-D points ``X`` (``(..., 3)``, camera frame).

        Returns ``(uv, valid)``: ``uv`` of shape ``(..., 2)`` (NaN where the
        point does not project validly) and the boolean ``valid`` of shape
        ``(...)``. With ``jacobians=True`` also ``d_uv_d_X`` ``(..., 2, 3)``
        and ``d_uv_d_params`` ``(..., 2, N)``.
        """
        pts, lead = as_batch(X, 3, "X")
        n = pts.shape[0]
        uv = np.empty((n, 2))
        valid = np.empty(n, dtype=bool)
        if not jacobians:
            self._impl.project_into(pts, uv, valid)
            return uv.reshape(lead + (2,)), valid.reshape(lead)
        k = len(self.param_names)
        d_x = np.empty((n, 2, 3))
        d_p = np.empty((n, 2, k))
        self._impl.project_jacobians_into(pts, uv, valid, d_x, d_p)
        return (uv.reshape(lead + (2,)), valid.reshape(lead),
                d_x.reshape(lead + (2, 3)), d_p.reshape(lead + (2, k)))

    def unproject(self, uv: Any, jacobians: bool = False):
        """Unit rays of pixels ``uv`` (``(..., 2)``).

        Returns ``(rays, valid)``: ``rays`` of shape ``(..., 3)`` (NaN where
        the pixel has no valid ray) and ``valid`` of shape ``(...)``. With
        ``jacobians=True`` also ``d_ray_d_uv`` ``(..., 3, 2)``.
        """
        pix, lead = as_batch(uv, 2, "uv")
        n = pix.shape[0]
        rays = np.empty((n, 3))
        valid = np.empty(n, dtype=bool)
        if not jacobians:
            self._impl.unproject_into(pix, rays, valid)
            return rays.reshape(lead + (3,)), valid.reshape(lead)
        d = np.empty((n, 3, 2))
        self._impl.unproject_jacobians_into(pix, rays, valid, d)
        return rays.reshape(lead + (3,)), valid.reshape(lead), d.reshape(lead + (3, 2))

    def __repr__(self) -> str:
        ps = ", ".join(f"{n}={v:.10g}" for n, v in zip(self.param_names, self._params))
        return f"{type(self).__name__}({ps}, size={self._size})"

    def __eq__(self, other: object) -> bool:
        return (type(other) is type(self) and self._size == other._size  # type: ignore[attr-defined]
                and bool(np.array_equal(self._params, other._params)))  # type: ignore[attr-defined]

    __hash__ = None  # type: ignore[assignment]


def _make_class(core_class: Any) -> type:
    names = tuple(core_class.param_names)
    doc = (f"The ``{core_class.name}`` camera model; parameters {', '.join(names)} "
           f"(see docs/models.md).\n\nConstruct with ``{core_class.__name__}("
           + ", ".join(f"{n}=..." for n in names) + ", size=(width, height))``.")
    return type(core_class.__name__, (CameraModel,), {
        "model": core_class.name,
        "model_id": int(core_class.id),
        "param_names": names,
        "lower_bounds": tuple(core_class.lower_bounds),
        "upper_bounds": tuple(core_class.upper_bounds),
        "neutral_shape": tuple(core_class.neutral_shape),
        "default_fixed": tuple(core_class.default_fixed),
        "held_if_unobservable": tuple(core_class.held_if_unobservable),
        "max_fit_angle": float(core_class.max_fit_angle),
        "_core_class": core_class,
        "__doc__": doc,
        "__module__": "conica",
    })


#: Registry name -> camera class, in the C++ registry's order.
MODELS = {c.name: _make_class(c) for c in _core.models}
globals().update({cls.__name__: cls for cls in MODELS.values()})
#: The parametric models, whose projection is a closed form of a few
#: parameters (every model but those with a prior on a correction field):
#: what ``--model auto`` chooses from unless told otherwise.
CLOSED_FORM_MODELS = tuple(name for name, cls in MODELS.items() if cls.prior_jacobian().shape[0] == 0)


def model_class(name: str) -> type:
    """The camera class of the registered model ``name`` (e.g. ``"eucm"``)."""
    try:
        return MODELS[name]
    except KeyError:
        raise InputError(f"unknown camera model '{name}' (known: {', '.join(MODELS)})") from None
