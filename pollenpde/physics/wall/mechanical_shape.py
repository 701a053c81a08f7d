"""The tip that the wall's mechanics builds (part 6, :mod:`~pollenpde.physics.wall.mechanics`):
its meridian, and the physics that is true of it, a wall that flows along the meridian and
thickens or thins.

Units: µm, s, MPa.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .shape import Meridian, effective_stress, membrane_stresses

#: The returned dome ends where 1 − r/a falls below this (its meridian then runs
#: within 10⁻⁴ a of the shank cylinder).
DOME_END = 1e-4


@dataclass(frozen=True)
class MechanicalShape(Meridian):
    """A tip whose wall's mechanics builds it
    (:func:`~pollenpde.physics.wall.mechanics.shape_from_mechanics`): the wall
    flows along the meridian and thickens or thins, so that its stresses, strain rates
    and deposition are its own (:meth:`stresses`, :meth:`strain_rates`,
    :meth:`deposition_rate`), not those of orthogonal growth at one thickness.

    The meridian's arrays run from the pole to where it comes within :data:`DOME_END`
    × a of the shank cylinder; `radius` is the cylinder's a.

    Attributes:
        nu: The material's flow coupling ν(s) (not (1 − κs/κθ)/2, which holds only for
            orthogonal growth).
        tube_radius: a = r(∞), µm.
        deposition: R(s) in µm/s.
        fluidity: Φ(s) in 1/(MPa s).
        speed: W(s), the wall material's speed along the meridian in the tip frame, µm/s
            (→ v_g on the shank).
        thickness: τ(s) in µm (→ τ∞ on the shank).
        meridional_strain_rate, hoop_strain_rate: ε̇s = dW/ds and ε̇θ = W cos φ / r
            in 1/s.
        pressure: The turgor p in MPa.
        eigenvalue: Π = p Φ₀ w / R(0) (secretion law), w the width of
            :func:`~.mechanics.shape_from_mechanics`, or the pole's strain rate ε̇₀ in
            1/s (fresh law).
        width: That w in µm.
        law: ``"secretion"`` or ``"fresh"``.
        growth_rate: v_g in µm/s.
        shank_thickness: τ∞ in µm.
        mass_flux: τ∞ v_g = M(∞)/a in µm²/s, the wall deposited per unit length of the
            shank's circumference.
        length_99, length_999: Axial distance from the pole to where r = 0.99 a and
            0.999 a, µm.
        fresh_fluidity, hardening_rate: The fresh law's Φ₁ in 1/(MPa s) and k in 1/s
            (None under the secretion law).
        yield_stress: σy in MPa (the strain rates carry its factor 1 − σy/σe).
    """

    nu: np.ndarray
    tube_radius: float
    deposition: np.ndarray
    fluidity: np.ndarray
    speed: np.ndarray
    thickness: np.ndarray
    meridional_strain_rate: np.ndarray
    hoop_strain_rate: np.ndarray
    pressure: float
    eigenvalue: float
    width: float
    law: str
    growth_rate: float
    shank_thickness: float
    mass_flux: float
    length_99: float
    length_999: float
    fresh_fluidity: float | None = None
    hardening_rate: float | None = None
    yield_stress: float = 0.0

    @property
    def radius(self) -> float:  # type: ignore[override]
        """The tube radius a = r(∞) in µm."""
        return self.tube_radius

    def stresses(self) -> tuple[np.ndarray, np.ndarray]:
        """(σs, σθ) in MPa of the wall at its own thickness τ(s) and turgor p
        (:func:`~pollenpde.physics.wall.shape.membrane_stresses`)."""
        return membrane_stresses(self.pressure, self.thickness, self.kappa_s, self.kappa_theta)

    def effective_stress(self) -> np.ndarray:
        """Effective stress σe in MPa (:func:`~pollenpde.physics.wall.shape.effective_stress`)."""
        return effective_stress(*self.stresses(), self.nu)

    def strain_rates(self) -> tuple[np.ndarray, np.ndarray]:
        """(ε̇s, ε̇θ) = (dW/ds, W cos φ / r) in 1/s, with the wall's tangential flow."""
        return self.meridional_strain_rate, self.hoop_strain_rate

    def deposition_rate(self) -> np.ndarray:
        """R(s) in µm/s, the deposition that built this wall."""
        return self.deposition

    @property
    def both_strain_rates(self) -> np.ndarray:
        """ε̇s then ε̇θ along the meridian, one array, 1/s."""
        return np.concatenate([self.meridional_strain_rate, self.hoop_strain_rate])

    @property
    def physical(self) -> bool:
        """Whether this is a wall of part 1: ε̇s, ε̇θ ≥ 0 (to 10⁻⁶ of their largest: the
        shots' round-off where the meridian joins the shank), τ > 0 and ν ∈ [0, ½]."""
        rates = self.both_strain_rates
        return bool(
            rates.min() >= -1e-6 * np.abs(rates).max()
            and self.thickness.min() > 0
            and self.nu.min() >= 0
            and self.nu.max() <= 0.5
        )
