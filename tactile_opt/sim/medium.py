"""The fluid the arm works in: density and viscosity, and named presets (pure Python).

The laboratory arm of the paper was tested in water and in dense sucrose solutions standing in
for well fluids. In the simulator a medium acts in two ways:

* **drag** — MuJoCo's ellipsoid fluid model (``fluidshape="ellipsoid"`` on the link, stylus
  and tip geoms; ``<option density viscosity>``): quadratic blunt/slender drag, lift and the
  viscous (Stokes) resistance of each geom's equivalent ellipsoid. The ellipsoid model is used,
  not MuJoCo's inertia-box model, because the arm's bodies carry point-mass inertias whose
  equivalent boxes (millimetres) bear no relation to the links' real shape.
* **buoyancy** — MuJoCo's fluid models have none (measured: zero fluid force at rest), so the
  simulator applies Archimedes' force ``ρ V |g|`` upwards at each link's centre (the links are
  tubes of radius ``ModelOptions.link_radius`` between the joints; the tip a sphere), and the
  controller's gravity compensation subtracts the same displaced masses (the fluid's density is
  known: it is the well's fluid).

Presets (:data:`MEDIA`), all at 20 °C:

* ``vacuum`` — no fluid forces at all (the model without a medium; the default).
* ``air`` — ρ = 1.204 kg/m³, μ = 1.81e-5 Pa·s (dry air at 1 atm).
* ``water`` — ρ = 998.2 kg/m³, μ = 1.002e-3 Pa·s.
* ``sucrose`` — 60 wt % aqueous sucrose, ρ = 1286.5 kg/m³, μ = 58.9e-3 Pa·s (CRC Handbook of
  Chemistry and Physics, "Concentrative properties of aqueous solutions: sucrose"): ~59× the
  viscosity and 1.29× the density of water, in the range of a drilling mud's density
  (1.1–2.0 g/cm³) and plastic viscosity (10–60 mPa·s), the paper's stand-in for well fluids.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from tactile_opt.errors import InvalidInputError, UnknownNameError

__all__ = ["MEDIA", "Medium", "medium_from_name"]


@dataclass(frozen=True)
class Medium:
    """A Newtonian fluid around the arm.

    Parameters
    ----------
    name : str
        Label of the medium (e.g. ``"water"``).
    density : float
        Mass density ρ [kg/m³] (>= 0; 0 with zero viscosity: no fluid forces).
    viscosity : float
        Dynamic viscosity μ [Pa·s] (>= 0), MuJoCo's ``option/viscosity``.
    """

    name: str
    density: float  # [kg/m³]
    viscosity: float  # [Pa·s]

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidInputError(f"Medium name must be a non-empty str, got {self.name!r}")
        for field in ("density", "viscosity"):
            v = getattr(self, field)
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise InvalidInputError(f"Medium {field} must be a number, got {v!r}")
            v = float(v)
            if not (math.isfinite(v) and v >= 0.0):
                raise InvalidInputError(f"Medium {field} must be finite and >= 0, got {v}")
            object.__setattr__(self, field, v)

    @property
    def active(self) -> bool:
        """Whether the medium exerts any force (density or viscosity positive)."""
        return self.density > 0.0 or self.viscosity > 0.0


#: Named presets (see the module docstring for the sources).
MEDIA: dict[str, Medium] = {
    "vacuum": Medium("vacuum", 0.0, 0.0),
    "air": Medium("air", 1.204, 1.81e-5),
    "water": Medium("water", 998.2, 1.002e-3),
    "sucrose": Medium("sucrose", 1286.5, 58.9e-3),
}


def medium_from_name(medium: str | Medium) -> Medium:
    """The preset called ``medium`` (a :class:`Medium` passes through).

    Raises
    ------
    UnknownNameError
        If the name is not a preset; the message lists the valid names.
    """
    if isinstance(medium, Medium):
        return medium
    if not isinstance(medium, str) or medium not in MEDIA:
        raise UnknownNameError("medium", medium, MEDIA)
    return MEDIA[medium]
