r"""The interface every primitive kind implements: :class:`PrimitiveKind` (numpy only).

A kind object bundles what the rest of the toolkit needs to know about one primitive kind,
apart from the exact geometry of its value type (distances, normals, rays, sampling, offsets,
which live in :mod:`tactile_opt.geometry`):

* **minimal parameterisation** — :attr:`~PrimitiveKind.param_names`, the free Cayley
  components :attr:`~PrimitiveKind.omega_mask` (at :attr:`~PrimitiveKind.omega_start` in the
  vector), :meth:`~PrimitiveKind.to_minimal` / :meth:`~PrimitiveKind.from_minimal`;
* **residual** — :meth:`~PrimitiveKind.distance`, the signed geometric distance as a CasADi
  expression. The kind never imports CasADi: the fitting backend passes the module in
  (``ca``), so ``tactile_opt.kinds`` stays numpy-only;
* **initialisers** — :meth:`~PrimitiveKind.starts`, automatic starts that need no guess;
* **dimensions and identification** — :attr:`~PrimitiveKind.dimension_index`,
  :meth:`~PrimitiveKind.measures`, :meth:`~PrimitiveKind.dimension_errors`,
  :meth:`~PrimitiveKind.axis` and the rule :meth:`~PrimitiveKind.identified`;
* **offset by the tip radius** and **perturbation band** — :meth:`~PrimitiveKind.offset`,
  :meth:`~PrimitiveKind.band` (delegated to the value type);
* **drawing** — :meth:`~PrimitiveKind.mesh`, a parametric surface patch (numpy; matplotlib
  stays in :mod:`tactile_opt.plotting`).
"""

from __future__ import annotations

import abc
from typing import Any, ClassVar, Protocol

import numpy as np

from tactile_opt._validation import FloatArray, as_positive
from tactile_opt.errors import InvalidInputError
from tactile_opt.geometry.frames import axis_angle
from tactile_opt.geometry.primitive import Primitive
from tactile_opt.kinds.frames import LocalFrame, cayley

__all__ = [
    "MATCH_GATE",
    "MAX_AXIS_ANGLE",
    "Mesh",
    "PrimitiveKind",
    "Start",
    "StartContext",
]

#: A start of a fit: ``(theta (dof,), r0 (3, 3))`` in local units.
Start = tuple[FloatArray, FloatArray]
#: A parametric surface patch ``(X, Y, Z)``, each (m, k) [m].
Mesh = tuple[FloatArray, FloatArray, FloatArray]
#: Largest axis angle [rad] between a fitted primitive and the true one it identifies (2°; the
#: junction's axes diverge by 5°).
MAX_AXIS_ANGLE = float(np.deg2rad(2.0))
#: A fit's supporting points must lie within this many σ of the true wall (median).
MATCH_GATE = 3.0


class StartContext(Protocol):
    """What an initialiser sees of the fit being started (all in local units)."""

    @property
    def local(self) -> FloatArray:
        """(N, 3) local points."""
        ...

    @property
    def weights(self) -> FloatArray:
        """(N,) non-negative weights."""
        ...

    @property
    def frame(self) -> LocalFrame:
        """The local frame of the fit."""
        ...

    def prefit(self, kind: str) -> Primitive | None:
        """The best fit of another kind to the same points (world units; cached), or None
        if it fails."""
        ...


class PrimitiveKind(abc.ABC):
    """One primitive kind (see the module docstring for what each member is for).

    Subclasses set the class attributes and implement the abstract methods; one instance per
    kind is registered in :mod:`tactile_opt.kinds.registry`.
    """

    #: Registry name (the value type's ``kind``).
    name: ClassVar[str]
    #: The geometry value type.
    primitive_type: ClassVar[type[Primitive]]
    #: Names of the minimal parameters, in order.
    param_names: ClassVar[tuple[str, ...]]
    #: Which Cayley components ``(ω_n, ω_a, ω_b)`` are free.
    omega_mask: ClassVar[tuple[bool, bool, bool]]
    #: Index of the first free Cayley component in the minimal vector.
    omega_start: ClassVar[int]
    #: Index of each :meth:`Primitive.dimensions` entry in ``to_params()``.
    dimension_index: ClassVar[dict[str, int]]
    #: Other kinds whose primitives may warm-start a fit of this kind (a cylinder is a cone
    #: with ψ = 0).
    warm_from: ClassVar[tuple[str, ...]] = ()
    #: Simpler kinds this kind becomes at a boundary of its parameters (a cone at ψ = 0 and an
    #: elliptic cylinder of equal semi-axes are cylinders). A fit of this kind is preferred
    #: to one of these only when its extra parameters are significant
    #: (:func:`tactile_opt.fitting.model_choice.extra_parameters_significant`).
    limits: ClassVar[tuple[str, ...]] = ()
    #: Starts refined by the full solver after screening (see :mod:`tactile_opt.fitting.nls`).
    refined: ClassVar[int] = 4
    #: Further ranked starts held in reserve: when the shortlist's optimum fails the χ² test
    #: at a given σ, they are screened again and the best ``refined`` solved (0: none).
    widened: ClassVar[int] = 0
    #: Starts (the cheapest by initial cost) that take the screening's batched Gauss–Newton
    #: steps, and the number of steps (0: rank by initial cost only).
    screened: ClassVar[int] = 64
    screen_iterations: ClassVar[int] = 5
    #: Dimensions the points must span to determine the surface (a plane: 2; coplanar points
    #: leave every other kind undetermined).
    min_rank: ClassVar[int] = 3
    #: Index of the curvature ``κ = 1/r`` of a nearest-point parameterisation (sphere,
    #: cylinder, cone), None otherwise.
    curvature_index: ClassVar[int | None] = None

    @property
    def dof(self) -> int:
        """Number of minimal parameters (degrees of freedom of the surface)."""
        return len(self.param_names)

    def __repr__(self) -> str:
        return f"<primitive kind {self.name!r}>"

    # -- minimal parameterisation -----------------------------------------------------------
    def full_omega(self, theta: FloatArray) -> FloatArray:
        """The three Cayley components of a minimal vector (zeros where the kind has a gauge)."""
        omega = np.zeros(3)
        free = np.flatnonzero(self.omega_mask)
        omega[free] = theta[self.omega_start : self.omega_start + len(free)]
        return omega

    def rotation(self, theta: FloatArray, r0: FloatArray) -> FloatArray:
        """The rotation ``R0 · C(ω)`` of a minimal vector, shape (3, 3)."""
        return r0 @ cayley(self.full_omega(theta))

    def recentred(self, theta: FloatArray, r0: FloatArray) -> Start:
        """The same surface with the reference rotation moved to it (``ω = 0``)."""
        out = np.array(theta, dtype=float)
        out[self.omega_start : self.omega_start + sum(self.omega_mask)] = 0.0
        return out, self.rotation(theta, r0)

    @abc.abstractmethod
    def to_minimal(self, primitive: Primitive, frame: LocalFrame) -> Start:
        """Minimal vector (with ``ω = 0``) and reference rotation of a world primitive of this
        kind or of one in :attr:`warm_from`."""

    @abc.abstractmethod
    def from_minimal(self, theta: FloatArray, rot: FloatArray, frame: LocalFrame) -> Primitive:
        """The world primitive of a minimal vector whose rotation ``R0·C(ω)`` is ``rot``;
        raises :class:`~tactile_opt.errors.InvalidInputError` if it is not a valid one."""

    # -- residual ---------------------------------------------------------------------------
    @abc.abstractmethod
    def distance(self, ca: Any, theta: Any, rot: Any, pts: Any) -> Any:
        """Signed geometric distances (B, 1) of local points ``pts`` (SX, B × 3), written with
        the CasADi module ``ca`` for the minimal vector ``theta`` and rotation ``rot``."""

    # -- initialisers -----------------------------------------------------------------------
    @abc.abstractmethod
    def starts(self, ctx: StartContext) -> list[Start]:
        """Automatic starts of a fit (no guess needed); the fitter screens and refines them."""

    def notes(self, theta: FloatArray) -> list[str]:
        """Remarks on a fitted minimal vector (e.g. a clamped curvature)."""
        return []

    # -- dimensions and identification ------------------------------------------------------
    def measures(self, primitive: Primitive) -> dict[str, float]:
        """Everything a user reads off a fitted primitive [m, rad]: its dimensions, plus
        derived quantities for some kinds (an elliptic cylinder's ovality)."""
        return primitive.dimensions()

    def stand_ins(self, truth: Primitive) -> tuple[Primitive, ...]:
        """Simpler walls that also identify the wall ``truth`` when matched within tolerance
        (the oracle tries the truth itself first, then these); none by default. An oval
        bore is also identified, as the paper scores it, by the cylinder of its mean radius."""
        return ()

    def dimension_errors(self, fitted: Primitive, truth: Primitive) -> dict[str, float]:
        """Relative error of each dimension of ``fitted`` against ``truth`` (same kind)."""
        td, fd = truth.dimensions(), fitted.dimensions()
        return {k: abs(fd[k] - v) / abs(v) for k, v in td.items()}

    def axis(self, primitive: Primitive) -> FloatArray | None:
        """The primitive's axis (cylinder, cone, torus, ...), None if it has none."""
        return getattr(primitive, "axis", None)

    def identified(
        self,
        fitted: Primitive,
        truth: Primitive,
        tolerance: float,
        *,
        points: FloatArray | None = None,
        sigma: float | None = None,
        max_axis_angle: float = MAX_AXIS_ANGLE,
    ) -> bool:
        """Whether ``fitted`` identifies the wall ``truth`` (the oracle rule).

        Same kind; every :meth:`dimension_errors` entry within ``tolerance``; the axis within
        ``max_axis_angle`` [rad] of the true one; and, if the fit's supporting ``points``
        (N, 3) [m] and the noise ``sigma`` [m] are given, their median distance to ``truth``
        within :data:`MATCH_GATE` σ.
        """
        tol = as_positive(tolerance, "tolerance")
        if fitted.kind != self.name or truth.kind != self.name:
            return False
        ta, fa = self.axis(truth), self.axis(fitted)
        if ta is not None and fa is not None and axis_angle(ta, fa) > max_axis_angle:
            return False
        if points is not None:
            if sigma is None:
                raise InvalidInputError("identified: points need sigma (the touch noise)")
            d = np.abs(truth.signed_distance(points))
            if float(np.median(d)) > MATCH_GATE * as_positive(sigma, "sigma"):
                return False
        return all(e <= tol for e in self.dimension_errors(fitted, truth).values())

    # -- offsets ------------------------------------------------------------------------------
    def offset(self, primitive: Primitive, delta: float) -> Primitive:
        """The primitive offset by the tip radius ``delta`` [m] (:meth:`Primitive.offset`)."""
        return primitive.offset(delta)

    def band(self, primitive: Primitive, bound: float) -> tuple[Primitive | None, Primitive | None]:
        """The bracketing band of a perturbed wall (:meth:`Primitive.band`)."""
        return primitive.band(bound)

    # -- random patches ---------------------------------------------------------------------
    @abc.abstractmethod
    def random_patch(self, rng: np.random.Generator, n: int) -> tuple[Primitive, FloatArray]:
        """A random primitive of this kind (bore-sized dimensions, random pose) and ``n``
        noise-free points (n, 3) [m] on a random partial patch of it (see
        :mod:`~tactile_opt.kinds.patches`); the ranges are in each kind's docstring."""

    # -- drawing --------------------------------------------------------------------------------
    @abc.abstractmethod
    def mesh(self, primitive: Primitive, support: FloatArray, margin: float, n: int) -> Mesh | None:
        """A parametric patch of ``primitive`` over the region its ``support`` points (K, 3)
        span plus ``margin`` [m], about ``n`` samples a side; None if there is nothing to draw."""
