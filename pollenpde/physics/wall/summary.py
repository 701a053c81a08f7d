"""The numbers of a solved or measured dome (main Figs. 2A, 2B), with units."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..constants import APEX_AREA, PRINTED_FUSION_RATE
from .outline import UNRESOLVED_SCATTER, MeasuredShape
from .parameters import WallParameters
from .shape import WallShape, mean_fusion_rate


def shape_summary(params: WallParameters, shape: WallShape) -> tuple[dict, dict]:
    """The numbers of a solved dome (main Figs. 2A, 2B), with units.

    Checks the shape against the other solver, the deposition balance
    ∫R dA = 2π a τ v_g and Laplace's law at the equator.

    Returns:
        (values, units)
    """
    deposition = shape.deposition_rate(params.growth_rate, params.thickness)
    expected = 2 * math.pi * shape.radius * params.thickness * params.growth_rate
    mean_rate = mean_fusion_rate()  # µm/min
    calibrated = shape.calibrated_deposition_rate(mean_rate / 60) * 60  # µm/min
    sigma_s, sigma_theta = shape.stresses(params.pressure, params.thickness)
    values = {
        "radius": shape.radius,
        "arc_length": shape.arc_length,
        "dome_length": shape.length,
        "dome_area": shape.dome_area,
        "dome_area_si": APEX_AREA,
        "tip_curvature": float(shape.kappa_s[0]),
        **(
            _fit_summary(shape)
            if isinstance(shape, MeasuredShape)
            else _solver_summary(params, shape)
        ),
        "deposition_balance_error": abs(shape.integrate(deposition) / expected - 1),
        "mean_fusion_rate": mean_rate,
        "mean_fusion_rate_si": PRINTED_FUSION_RATE,
        "peak_deposition_rate": float(calibrated.max()),
        "sigma_pole": float(sigma_s[0]),
        "sigma_theta_equator": float(sigma_theta[-1]),
        "laplace_stress": params.pressure * shape.radius / params.thickness,
    }
    units = {
        "radius": "µm", "arc_length": "µm", "dome_length": "µm", "dome_area": "µm²",
        "dome_area_si": "µm²", "tip_curvature": "1/µm",
        "method_difference": "max |Δr|, |Δz| between methods / a",
        "deposition_balance_error": "|∫R dA / (2π a τ v_g) − 1|",
        "mean_fusion_rate": "µm/min (N_V V_ves / S_A)", "mean_fusion_rate_si": "µm/min (printed)",
        "peak_deposition_rate": "µm/min", "sigma_pole": "MPa",
        "sigma_theta_equator": "MPa", "laplace_stress": "MPa (p a / τ)",
        "smoothing": "µm³ (spline penalty λ)", "scatter": "µm (RMS distance from the fit)",
        "unresolved": f"µm (end of the dome within {UNRESOLVED_SCATTER:g} × scatter of the shank)",
        "unresolved_fraction": "of S",
        "equator_exponent": "q of a − r ∝ (z − z_e)^q at the equator",
        "outline_distance": "µm (largest, measured vs re-solved from ν)",
        "outline_distance_fraction": "of a", "nu_band_max": "largest s.d. of ν on the dome",
    }  # fmt: skip
    return values, units


def _solver_summary(params: WallParameters, shape: WallShape) -> dict:
    """The solve's steps and its difference from the other method (max ∣Δr∣, ∣Δz∣ / a)."""
    other_method = "iteration" if params.method == "shooting" else "shooting"
    other = dataclasses.replace(params, method=other_method).make_shape()
    s_common = np.linspace(0, shape.arc_length, 201)
    difference = max(
        np.max(np.abs(np.interp(s_common, shape.s, a) - np.interp(s_common, other.s, b)))
        for a, b in ((shape.r, other.r), (shape.z, other.z))
    )
    return {
        "method": params.method,
        "solver_steps": shape.iterations,
        "method_difference": float(difference / shape.radius),
    }


def _fit_summary(shape: MeasuredShape) -> dict:
    """How well a measured outline is fitted and re-solved from its ν."""
    distance, fraction = shape.residual()
    return {
        "points": int(shape.outline.points.shape[1]),
        "smoothing": shape.outline.smoothing,
        "scatter": shape.outline.scatter,
        "unresolved": shape.outline.unresolved,
        "unresolved_fraction": shape.outline.unresolved / shape.arc_length,
        "equator_exponent": shape.outline.exponent,
        "outline_distance": distance,
        "outline_distance_fraction": fraction,
        "nu_band_max": float(shape.nu_band.max()),
    }
