"""
conica's C++ core: camera models (see conica.models for the Python API)
"""

from collections.abc import Sequence
from typing import Annotated, overload

import numpy
from numpy.typing import NDArray


class EUCM:
    def __init__(self, params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> None: ...

    name: str = 'eucm'

    id: int = 1

    param_names: tuple = ('fu', 'fv', 'u0', 'v0', 'alpha', 'beta')

    lower_bounds: tuple = ...

    upper_bounds: tuple = ...

    neutral_shape: tuple = (0.5, 1.0)

    default_fixed: tuple = ()

    held_if_unobservable: tuple = ()

    max_fit_angle: float = 3.141592653589793

    @staticmethod
    def check_params(params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> str:
        """
        The first problem with params, or '' where they are in the model's domain.
        """

    @staticmethod
    def seed_from_eucm(eucm_params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> list[float]:
        """The start of a fit of this model to the EUCM camera with eucm_params."""

    @property
    def params(self) -> list[float]: ...

    def project_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def project_jacobians_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_uv_d_X: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, 3), order='C', device='cpu')], d_uv_d_params: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, None), order='C', device='cpu')]) -> None: ...

    def unproject_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def unproject_jacobians_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_ray_d_uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 3, 2), order='C', device='cpu')]) -> None: ...

class UCM:
    def __init__(self, params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> None: ...

    name: str = 'ucm'

    id: int = 2

    param_names: tuple = ('fu', 'fv', 'u0', 'v0', 'xi')

    lower_bounds: tuple = (0.0, 0.0, float('-inf'), float('-inf'), 0.0)

    upper_bounds: tuple = ...

    neutral_shape: tuple = (1.0)

    default_fixed: tuple = ()

    held_if_unobservable: tuple = ()

    max_fit_angle: float = 3.141592653589793

    @staticmethod
    def check_params(params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> str:
        """
        The first problem with params, or '' where they are in the model's domain.
        """

    @staticmethod
    def seed_from_eucm(eucm_params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> list[float]:
        """The start of a fit of this model to the EUCM camera with eucm_params."""

    @property
    def params(self) -> list[float]: ...

    def project_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def project_jacobians_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_uv_d_X: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, 3), order='C', device='cpu')], d_uv_d_params: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, None), order='C', device='cpu')]) -> None: ...

    def unproject_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def unproject_jacobians_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_ray_d_uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 3, 2), order='C', device='cpu')]) -> None: ...

class UCMD:
    def __init__(self, params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> None: ...

    name: str = 'ucmd'

    id: int = 3

    param_names: tuple = ...

    lower_bounds: tuple = ...

    upper_bounds: tuple = ...

    neutral_shape: tuple = (1.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    default_fixed: tuple = ()

    held_if_unobservable: tuple = ('xi')

    max_fit_angle: float = 3.141592653589793

    @staticmethod
    def check_params(params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> str:
        """
        The first problem with params, or '' where they are in the model's domain.
        """

    @staticmethod
    def seed_from_eucm(eucm_params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> list[float]:
        """The start of a fit of this model to the EUCM camera with eucm_params."""

    @property
    def params(self) -> list[float]: ...

    @property
    def fold_r2(self) -> float: ...

    def project_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def project_jacobians_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_uv_d_X: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, 3), order='C', device='cpu')], d_uv_d_params: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, None), order='C', device='cpu')]) -> None: ...

    def unproject_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def unproject_jacobians_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_ray_d_uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 3, 2), order='C', device='cpu')]) -> None: ...

class DoubleSphere:
    def __init__(self, params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> None: ...

    name: str = 'ds'

    id: int = 4

    param_names: tuple = ('fu', 'fv', 'u0', 'v0', 'xi', 'alpha')

    lower_bounds: tuple = ...

    upper_bounds: tuple = ...

    neutral_shape: tuple = (0.0, 0.5)

    default_fixed: tuple = ()

    held_if_unobservable: tuple = ()

    max_fit_angle: float = 3.141592653589793

    @staticmethod
    def check_params(params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> str:
        """
        The first problem with params, or '' where they are in the model's domain.
        """

    @staticmethod
    def seed_from_eucm(eucm_params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> list[float]:
        """The start of a fit of this model to the EUCM camera with eucm_params."""

    @property
    def params(self) -> list[float]: ...

    def project_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def project_jacobians_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_uv_d_X: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, 3), order='C', device='cpu')], d_uv_d_params: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, None), order='C', device='cpu')]) -> None: ...

    def unproject_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def unproject_jacobians_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_ray_d_uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 3, 2), order='C', device='cpu')]) -> None: ...

class KannalaBrandt4:
    def __init__(self, params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> None: ...

    name: str = 'kb4'

    id: int = 5

    param_names: tuple = ('fu', 'fv', 'u0', 'v0', 'k1', 'k2', 'k3', 'k4')

    lower_bounds: tuple = ...

    upper_bounds: tuple = ...

    neutral_shape: tuple = (0.0, 0.0, 0.0, 0.0)

    default_fixed: tuple = ()

    held_if_unobservable: tuple = ()

    max_fit_angle: float = 3.141592653589793

    @staticmethod
    def check_params(params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> str:
        """
        The first problem with params, or '' where they are in the model's domain.
        """

    @staticmethod
    def seed_from_eucm(eucm_params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> list[float]:
        """The start of a fit of this model to the EUCM camera with eucm_params."""

    @property
    def params(self) -> list[float]: ...

    @property
    def theta_max(self) -> float: ...

    def project_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def project_jacobians_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_uv_d_X: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, 3), order='C', device='cpu')], d_uv_d_params: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, None), order='C', device='cpu')]) -> None: ...

    def unproject_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def unproject_jacobians_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_ray_d_uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 3, 2), order='C', device='cpu')]) -> None: ...

class Pinhole:
    def __init__(self, params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> None: ...

    name: str = 'pinhole'

    id: int = 6

    param_names: tuple = ...

    lower_bounds: tuple = ...

    upper_bounds: tuple = ...

    neutral_shape: tuple = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)

    default_fixed: tuple = ('k4', 'k5', 'k6')

    held_if_unobservable: tuple = ()

    max_fit_angle: float = 1.3089969389957472

    @staticmethod
    def check_params(params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> str:
        """
        The first problem with params, or '' where they are in the model's domain.
        """

    @staticmethod
    def seed_from_eucm(eucm_params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> list[float]:
        """The start of a fit of this model to the EUCM camera with eucm_params."""

    @property
    def params(self) -> list[float]: ...

    @property
    def fold_r2(self) -> float: ...

    def project_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def project_jacobians_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_uv_d_X: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, 3), order='C', device='cpu')], d_uv_d_params: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, None), order='C', device='cpu')]) -> None: ...

    def unproject_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def unproject_jacobians_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_ray_d_uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 3, 2), order='C', device='cpu')]) -> None: ...

class FOV:
    def __init__(self, params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> None: ...

    name: str = 'fov'

    id: int = 7

    param_names: tuple = ('fu', 'fv', 'u0', 'v0', 'w')

    lower_bounds: tuple = (0.0, 0.0, float('-inf'), float('-inf'), 0.0)

    upper_bounds: tuple = ...

    neutral_shape: tuple = (1.0)

    default_fixed: tuple = ()

    held_if_unobservable: tuple = ()

    max_fit_angle: float = 3.141592653589793

    @staticmethod
    def check_params(params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> str:
        """
        The first problem with params, or '' where they are in the model's domain.
        """

    @staticmethod
    def seed_from_eucm(eucm_params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> list[float]:
        """The start of a fit of this model to the EUCM camera with eucm_params."""

    @property
    def params(self) -> list[float]: ...

    def project_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def project_jacobians_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_uv_d_X: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, 3), order='C', device='cpu')], d_uv_d_params: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, None), order='C', device='cpu')]) -> None: ...

    def unproject_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def unproject_jacobians_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_ray_d_uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 3, 2), order='C', device='cpu')]) -> None: ...

class SplinedEUCM:
    def __init__(self, params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> None: ...

    name: str = 'eucm_spline'

    id: int = 8

    param_names: tuple = ...

    lower_bounds: tuple = ...

    upper_bounds: tuple = ...

    neutral_shape: tuple = ...

    default_fixed: tuple = ('theta_max')

    held_if_unobservable: tuple = ()

    max_fit_angle: float = 3.0

    @staticmethod
    def check_params(params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> str:
        """
        The first problem with params, or '' where they are in the model's domain.
        """

    @staticmethod
    def seed_from_eucm(eucm_params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> list[float]:
        """The start of a fit of this model to the EUCM camera with eucm_params."""

    @property
    def params(self) -> list[float]: ...

    @staticmethod
    def prior_jacobian() -> list[float]:
        """
        The Jacobian of the model's prior residuals (constant: the prior is linear), row-major, flattened.
        """

    def project_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def project_jacobians_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_uv_d_X: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, 3), order='C', device='cpu')], d_uv_d_params: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, None), order='C', device='cpu')]) -> None: ...

    def unproject_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def unproject_jacobians_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_ray_d_uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 3, 2), order='C', device='cpu')]) -> None: ...

class EUCMT:
    def __init__(self, params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> None: ...

    name: str = 'eucmt'

    id: int = 9

    param_names: tuple = ...

    lower_bounds: tuple = ...

    upper_bounds: tuple = ...

    neutral_shape: tuple = (0.5, 1.0, 0.0, 0.0)

    default_fixed: tuple = ()

    held_if_unobservable: tuple = ('t1', 't2')

    max_fit_angle: float = 3.141592653589793

    @staticmethod
    def check_params(params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> str:
        """
        The first problem with params, or '' where they are in the model's domain.
        """

    @staticmethod
    def seed_from_eucm(eucm_params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> list[float]:
        """The start of a fit of this model to the EUCM camera with eucm_params."""

    @property
    def params(self) -> list[float]: ...

    def project_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def project_jacobians_into(self, X: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_uv_d_X: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, 3), order='C', device='cpu')], d_uv_d_params: Annotated[NDArray[numpy.float64], dict(shape=(None, 2, None), order='C', device='cpu')]) -> None: ...

    def unproject_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

    def unproject_jacobians_into(self, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')], d_ray_d_uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 3, 2), order='C', device='cpu')]) -> None: ...

models: list = ...

def set_batch_isa(isa: str) -> None:
    """
    Makes every later batch project / unproject use the instruction set 'scalar', 'avx2', 'avx512' or 'neon' (process-wide; ValueError where this CPU lacks it). The default is the widest available, capped by the environment variable CONICA_SIMD.
    """

def batch_isa() -> str:
    """The instruction set the batch calls use now."""

def available_batch_isas() -> list[str]:
    """The instruction sets this CPU and build have, narrowest first."""

def eucm_conic_type(alpha: float) -> str: ...

def eucm_max_ray_angle(alpha: float, beta: float) -> float: ...

def eucm_max_unproject_radius(alpha: float, beta: float) -> float: ...

def eucm_projection_curve(alpha: float, beta: float, theta: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)], rz: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')]) -> None: ...

def eucm_from_ucm(ucm_params: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C', device='cpu', writable=False)]) -> list[float]: ...

class CalibrationFailure(ValueError):
    pass

def solve(cameras: list, fixed: Sequence[Sequence[str]], T_cam_rig: Annotated[NDArray[numpy.float64], dict(shape=(None, 7), order='C', device='cpu', writable=False)], targets: Sequence[Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)]], num_frames: int, keys: Annotated[NDArray[numpy.int32], dict(shape=(None, 4), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], T_rig_target: Annotated[NDArray[numpy.float64], dict(shape=(None, 7), order='C', device='cpu', writable=False)], use: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu', writable=False)] | None = None, loss: str = 'huber', loss_scale_px: float = 1.0, max_iterations: int = 100, compute_covariance: bool = True, threads: int = 1, bow_basis: Sequence[Annotated[NDArray[numpy.float64], dict(shape=(None, 3, 2), order='C', device='cpu', writable=False)]] = [], bow_group: Sequence[Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C', device='cpu', writable=False)]] = [], bow: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)] | None = None, solve_bow: bool = True) -> dict:
    """
    One Ceres solve of eq. 52 (conica/calib/solve.hpp). cameras: model objects; fixed: per camera
    the names held fixed; T_cam_rig (C, 7); targets: (P, 3) arrays; keys (M, 4) int32 = camera,
    frame, target, point; uv (M, 2); T_rig_target (num_frames * len(targets), 7), NaN rows for
    unknown views; use (M,) bool or None; bow_basis: per target a (P, 3, 2) array B (point i moves
    by B[i] @ bow, problem.hpp; its bow is then solved, or held with solve_bow=False) or a
    (0, 3, 2) array (a rigid target), or [] for all rigid; bow_group: per target a (P,) int32 array
    (point i bows with group bow_group[i], one group per board of a multi-board target) or a (0,)
    array (one group), or [] for one group each; bow (G, 2) the initial bows of every target's
    groups, targets in order (G = T for one group each; default 0).
    Poses are qw qx qy qz tx ty tz. Returns a dict:
    cameras, T_cam_rig, T_rig_target (NaN rows where unknown), residuals (M, 2) = projected -
    observed (NaN where invalid or unposed), covariance (per camera (N, N) or None),
    covariance_message, extrinsics_covariance (per camera the 6 x 6 of T_cam_rig in its tangent
    space, rotation vector on the left then translation; None for camera 0) and its _message,
    bow (G, 2) per bow group as the argument bow, bow_covariance (per group (2, 2) or None) and
    its _message,
    initial_cost, final_cost, iterations, converged, message, solve_s.
    """

def robust_fit(cameras: list, fixed: Sequence[Sequence[str]], T_cam_rig: Annotated[NDArray[numpy.float64], dict(shape=(None, 7), order='C', device='cpu', writable=False)], targets: Sequence[Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)]], num_frames: int, keys: Annotated[NDArray[numpy.int32], dict(shape=(None, 4), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], T_rig_target: Annotated[NDArray[numpy.float64], dict(shape=(None, 7), order='C', device='cpu', writable=False)], inliers: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu', writable=False)] | None = None, loss: str = 'huber', loss_scale_px: float = 1.0, max_iterations: int = 100, compute_covariance: bool = True, threads: int = 1, bow_basis: Sequence[Annotated[NDArray[numpy.float64], dict(shape=(None, 3, 2), order='C', device='cpu', writable=False)]] = [], bow_group: Sequence[Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C', device='cpu', writable=False)]] = [], bow: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)] | None = None, solve_bow: bool = True) -> dict:
    """
    The robust fit of conica/calib/solve.hpp: outlier rounds, view rejection, a last solve without
    the loss and its covariance. Arguments as solve(); inliers (M,) bool or None is the starting
    classification. Returns solve()'s dict (solve_s over every round) with status (M,) uint8
    (0 inlier, 1 outlier, 2 invalid, 3 view rejected), view_rejected (per view, why; '' where
    used), threshold_px (per camera) and rounds. Raises CalibrationFailure (a ValueError) when
    fewer than 3 views can be fitted, ValueError for bad input.
    """

@overload
def rectify_maps(camera: EUCM, source_width: int, source_height: int, view: str, fx: float, fy: float, cx: float, cy: float, width: int, height: int, R_source_from_virtual: Annotated[NDArray[numpy.float64], dict(shape=(3, 3), order='C', device='cpu', writable=False)], map_x: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], map_y: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], mask: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu')], num_threads: int) -> None: ...

@overload
def rectify_maps(camera: UCM, source_width: int, source_height: int, view: str, fx: float, fy: float, cx: float, cy: float, width: int, height: int, R_source_from_virtual: Annotated[NDArray[numpy.float64], dict(shape=(3, 3), order='C', device='cpu', writable=False)], map_x: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], map_y: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], mask: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu')], num_threads: int) -> None: ...

@overload
def rectify_maps(camera: UCMD, source_width: int, source_height: int, view: str, fx: float, fy: float, cx: float, cy: float, width: int, height: int, R_source_from_virtual: Annotated[NDArray[numpy.float64], dict(shape=(3, 3), order='C', device='cpu', writable=False)], map_x: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], map_y: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], mask: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu')], num_threads: int) -> None: ...

@overload
def rectify_maps(camera: DoubleSphere, source_width: int, source_height: int, view: str, fx: float, fy: float, cx: float, cy: float, width: int, height: int, R_source_from_virtual: Annotated[NDArray[numpy.float64], dict(shape=(3, 3), order='C', device='cpu', writable=False)], map_x: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], map_y: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], mask: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu')], num_threads: int) -> None: ...

@overload
def rectify_maps(camera: KannalaBrandt4, source_width: int, source_height: int, view: str, fx: float, fy: float, cx: float, cy: float, width: int, height: int, R_source_from_virtual: Annotated[NDArray[numpy.float64], dict(shape=(3, 3), order='C', device='cpu', writable=False)], map_x: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], map_y: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], mask: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu')], num_threads: int) -> None: ...

@overload
def rectify_maps(camera: Pinhole, source_width: int, source_height: int, view: str, fx: float, fy: float, cx: float, cy: float, width: int, height: int, R_source_from_virtual: Annotated[NDArray[numpy.float64], dict(shape=(3, 3), order='C', device='cpu', writable=False)], map_x: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], map_y: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], mask: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu')], num_threads: int) -> None: ...

@overload
def rectify_maps(camera: FOV, source_width: int, source_height: int, view: str, fx: float, fy: float, cx: float, cy: float, width: int, height: int, R_source_from_virtual: Annotated[NDArray[numpy.float64], dict(shape=(3, 3), order='C', device='cpu', writable=False)], map_x: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], map_y: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], mask: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu')], num_threads: int) -> None: ...

@overload
def rectify_maps(camera: SplinedEUCM, source_width: int, source_height: int, view: str, fx: float, fy: float, cx: float, cy: float, width: int, height: int, R_source_from_virtual: Annotated[NDArray[numpy.float64], dict(shape=(3, 3), order='C', device='cpu', writable=False)], map_x: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], map_y: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], mask: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu')], num_threads: int) -> None: ...

@overload
def rectify_maps(camera: EUCMT, source_width: int, source_height: int, view: str, fx: float, fy: float, cx: float, cy: float, width: int, height: int, R_source_from_virtual: Annotated[NDArray[numpy.float64], dict(shape=(3, 3), order='C', device='cpu', writable=False)], map_x: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], map_y: Annotated[NDArray[numpy.float32], dict(shape=(None, None), order='C', device='cpu')], mask: Annotated[NDArray[numpy.uint8], dict(shape=(None, None), order='C', device='cpu')], num_threads: int) -> None: ...

def rotation_source_from_virtual(yaw: float, pitch: float, roll: float, R: Annotated[NDArray[numpy.float64], dict(shape=(3, 3), order='C', device='cpu')]) -> None: ...

def view_rays(view: str, fx: float, fy: float, cx: float, cy: float, width: int, height: int, uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu', writable=False)], rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...

def view_project(view: str, fx: float, fy: float, cx: float, cy: float, width: int, height: int, rays: Annotated[NDArray[numpy.float64], dict(shape=(None, 3), order='C', device='cpu', writable=False)], uv: Annotated[NDArray[numpy.float64], dict(shape=(None, 2), order='C', device='cpu')], valid: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C', device='cpu')]) -> None: ...
