"""The reproduction report: each computed number beside the value the SI states.

:func:`write_report` turns the summary of ``pollenpde reproduce`` into
``report.md``; every number in it is taken from the summary, printed with
six significant digits.
"""

from __future__ import annotations

import math
from pathlib import Path

from ..physics.constants import (
    APEX_AREA,
    PACKING_LIMIT,
    PRINTED_FUSION_RATE,
    SI_FRINGE_STEPS,
    SI_SURFACE_TENSION,
)
from ..physics.wall.shape import DEFAULT_RADIUS
from ..runs.results import claim_settings, value_label


def number(value) -> str:
    """A number as the report prints it (six significant digits; – for an undefined one)."""
    return "–" if value is None else f"{value:.6g}"


def comparisons(summary: dict) -> list[tuple[str, float, str, str, str]]:
    """Rows (quantity, computed, SI value, difference, what it means) of the report."""
    wall, fringe = summary["wall"], summary["fringe"]
    actin, ves = summary["actin"], summary["vesicles"]
    slope = actin["slope_over_pi_per_length"]
    branch = -1 if slope < 0 else 1

    def relative(computed, stated):
        return f"{100 * (computed / stated - 1):+.1f} %"

    return [
        ("mean fusion rate R̄ (µm/min)", wall["mean_fusion_rate"], f"{PRINTED_FUSION_RATE:g}",
         relative(wall["mean_fusion_rate"], PRINTED_FUSION_RATE),
         "N_V V_ves / S_A with the SI's own numbers; the SI prints a value 1 % lower."),
        ("dome area (µm²)", wall["dome_area"], f"{APEX_AREA:g}",
         relative(wall["dome_area"], APEX_AREA), _dome_source(summary)),
        ("surface tension (J/m²)", fringe["surface_tension"], f"≈ {SI_SURFACE_TENSION:g}",
         relative(fringe["surface_tension"], SI_SURFACE_TENSION),
         "L_c G k_B T with the SI's numbers; the SI quotes only the order of magnitude."),
        ("fringe time t_i (Δt)", actin["fringe_step"], f"{SI_FRINGE_STEPS}",
         relative(actin["fringe_step"], SI_FRINGE_STEPS),
         "Our t_i is the steepest rise of ∫∫N after the binding transient; the SI read it "
         "off its Fig. 1C. It depends on L, ξ̄ and the grid, which the SI does not give."),
        ("eq. 22 slope × L/π", slope, f"{branch} ({'eq. 22' if branch < 0 else 'mirror'})",
         f"{slope - branch:+.3g}",
         f"The line fitted to Θ̄(x) at t_i has the slope {slope:.2f} π/L (eq. 22: −π/L, "
         f"its mirror: +π/L); the run chose the "
         f"{'branch of eq. 22' if branch < 0 else 'mirror branch'}."),
        ("eq. 22 fit R²", actin["r_squared"], "(fitted)", "–",
         f"A line explains {100 * actin['r_squared']:.0f} % of the variance of Θ̄(x); "
         f"a sigmoid explains {100 * actin['sigmoid_r_squared']:.1f} %."),
        ("eq. 22 fit R², weighted by ∫N dΘ", actin["weighted_r_squared"], "(fitted)", "–",
         f"The same line fit with each x weighted by its network density (slope "
         f"{actin['weighted_slope_over_pi_per_length']:.2f} π/L): positions that hold "
         f"almost no network count for little."),
        ("eq. 22 intercept (rad)", actin["intercept"], f"{-math.pi / 2:.4f}",
         f"{actin['intercept'] + math.pi / 2:+.3g}",
         "Θ̄ at the axis: barbed ends backward, as the SI's initial bundle."),
        ("growth arrest: flux angle (rad)", ves["arrest_flux_angle"],
         "not significantly different", "–",
         "‖J‖-weighted mean angle between the flux of normal growth and of growth arrest "
         f"({math.degrees(ves['arrest_flux_angle']):.1f}°)."),
        ("growth arrest: density L2", ves["arrest_density_l2"],
         "not significantly different", "–",
         "Relative L2 difference of the normalised densities of normal growth and "
         "growth arrest (without secretion the clear zone fills)."),
        ("delivered flux / secretion", ves["delivered_over_secretion"], "≫ 1 (qualitative)",
         "–",
         "Vesicles delivered across the front per vesicle secreted by the dome; "
         + ("above 1, so the streaming, not the secretion, sets the flux pattern, as the SI "
            "argues." if ves["delivered_over_secretion"] > 1 else "not above 1, against the SI.")),
        ("largest vesicle volume fraction φ", ves["max_volume_fraction"],
         f"≤ {PACKING_LIMIT} (packing)", "–",
         "ρ V_ves at its largest; the exclusion flux keeps it below random close packing."),
        ("clear-zone mean volume fraction φ", ves["clear_zone_volume_fraction"], "–", "–",
         "Volume-weighted mean of ρ V_ves in the clear zone."),
    ]  # fmt: skip


def _dome_source(summary: dict) -> str:
    """Where the dome of every part comes from, for the dome area's row: a measured
    outline's, with how the tube's lengths and the tip's radius follow it."""
    wall, ves = summary["wall"], summary["vesicles"]
    if "contour" not in wall:
        return "The default ν profile and tube radius are chosen to give the SI's apex area."
    lengths = (
        f"the SI tube's × a/{DEFAULT_RADIUS:g} µm = {ves['length_scale']:.3g}"
        if ves["size_scaling"] == "radius"
        else "in µm as given"
    )
    radius = {"held": "holds the outline's radius", "predicted": "predicts its own radius"}
    tip = summary.get("tip", {}).get("radius_mode")
    return (
        f"The dome of every part, the tip's included, is the measured outline's "
        f"({wall['contour']}, a = {wall['radius']:.4g} µm); the SI's area is that of its own "
        f"tube. The vesicle tube's lengths (the shank, the fringe's distance and band, the "
        f"capillary length, the switches, the grid and the mesh) are {lengths} ([vesicles] "
        f"size_scaling)" + (f"; the tip {radius[tip]} ([tip] radius)." if tip in radius else ".")
    )


def verdict_lines(heading: str, intro: str, rows: dict, label: str) -> list[str]:
    """A table of rows with a value, a target and whether each holds, under a heading;
    `intro` gets the count held."""
    held = sum(row["holds"] for row in rows.values())
    lines = [f"## {heading}", "", f"{held} of {len(rows)} {intro}", "",
             f"| {label} | value | target | holds |", "|---|---|---|---|"]  # fmt: skip
    for name, row in rows.items():
        verdict = "yes" if row["holds"] else "**no**"
        lines.append(f"| {name} | {number(row['value'])} | {row['target']} | {verdict} |")
    return lines


def claims_lines(claims: dict) -> list[str]:
    """The SI's statements about the actin run as a table, computed (runs.observations)."""
    return verdict_lines("The SI's statements about the actin run",
                         "hold in this run (thresholds: docs/model.md, part 2).", claims,
                         "statement")  # fmt: skip


def tip_lines(observations: dict) -> list[str]:
    """Part 5, the self-consistent tip, against the dome it starts from: the SI's, or the
    measured outline's (runs.observations)."""
    return verdict_lines("Part 5: the self-consistent tip against its reference dome",
                         "hold (docs/model.md, part 5).", observations, "row")  # fmt: skip


def claims_table(
    rows: list[dict], by=("actin.length", "actin.num_x", "actin.noise_mean")
) -> list[str]:
    """An actin claims sweep (results.csv rows) as a table: one line per setting.

    Each line gives the setting (:func:`~pollenpde.runs.results.claim_settings` of
    `by`), its points, the claims held (mean and range), and the claims that
    hold at every one of its points.
    """

    header = " | ".join(key.partition(".")[2] for key in by)
    lines = [f"| {header} | points | claims held (mean, range) | holding at every point |",
             "|" + "---|" * (len(by) + 3)]  # fmt: skip
    for setting, held, always in claim_settings(rows, by)[1]:
        values = " | ".join(value_label(value) for value in setting)
        lines.append(
            f"| {values} | {len(held)} | {sum(held) / len(held):.1f} ({min(held)}–{max(held)}) "
            f"| {'; '.join(always) or '–'} |"
        )
    return lines


def scorecard_lines(observations: dict) -> list[str]:
    """The observations scorecard as a table: each claim in each geometry, computed."""
    geometries = list(observations)
    claims = list(dict.fromkeys(claim for rows in observations.values() for claim in rows))
    held = {name: sum(row["holds"] for row in rows.values()) for name, rows in observations.items()}
    lines = [
        "## Observations scorecard",
        "",
        "Each row is computed from steady states of the vesicle model "
        "(pollenpde.runs.observations); "
        + "; ".join(
            f"{name}: {held[name]} of {len(observations[name])} hold" for name in geometries
        )
        + ".",
        "",
        "| claim | target | " + " | ".join(f"{name} | holds" for name in geometries) + " |",
        "|---|---|" + "---|---|" * len(geometries),
    ]
    for claim in claims:
        target = next(rows[claim]["target"] for rows in observations.values() if claim in rows)
        cells = []
        for name in geometries:
            row = observations[name].get(claim)
            cells += (
                ["–", "–"]
                if row is None
                else [number(row["value"]), "yes" if row["holds"] else "**no**"]
            )
        lines.append(f"| {claim} | {target} | " + " | ".join(cells) + " |")
    return lines


def _scorecards(summary: dict) -> dict:
    """The scorecard of each geometry; with an orientation from the actin run, each beside
    the one of eq. 22."""
    chain = summary["observations"]
    if "observations_eq22" not in summary:
        return chain
    source = summary["orientation_source"]
    return {
        f"{name}, {label}": rows
        for name in chain
        for label, rows in ((source, chain[name]), ("eq. 22", summary["observations_eq22"][name]))
    }


def measured_growth_lines(measured: dict | None) -> list[str]:
    """Where the growth rate and the mean deposition came from: the SI, or a record."""
    if measured is None:
        return []
    period = measured["period_min"]
    return [
        f"Growth rate: {measured['growth_rate_per_min']:.4g} µm/min, measured "
        f"({measured['source']}), not the SI's 7 µm/min; the mean deposition R̄ = "
        f"{measured['mean_fusion_rate_per_min']:.4g} µm/min is the SI's N_V V_ves / S_A "
        f"scaled by it. The record's period: "
        f"{'none' if period is None else f'{period:.3g} min'}.",
        "",
    ]


#: How the report names the vesicles' velocity and their populations.
FLOW_NAMES = {"prescribed": "the motors' prescribed field (part 4)",
              "computed": "the computed Stokes streaming (part 7)"}  # fmt: skip
BINDING_NAMES = {"none": "one population", "actin": "bound to the actin and free (part 9)"}


def vesicle_line(vesicles: dict) -> str:
    """The vesicles of the scorecard: their velocity, populations and the vesicle part's
    supply, with how it was calibrated."""
    ratio = vesicles["delivered_over_secretion"]
    delivered = "no secretion" if ratio is None else f"delivered = {ratio:.3g} × secretion"
    return (
        f"Vesicles: {FLOW_NAMES[vesicles['flow']]}, {BINDING_NAMES[vesicles['binding']]}; "
        f"the vesicle part's supply ρ_s = {vesicles['inflow_density']:.4g} vesicles/µm³ "
        f"(calibration: {vesicles['supply_calibration']}; {delivered})."
    )


def write_report(path: Path, summary: dict, figures: list[str]) -> Path:
    """Write ``report.md``: the comparison table and the figures."""
    rows = comparisons(summary)
    lines = [
        "# pollenpde: reproduction of Kroeger et al. (Biophys. J. 2009)",
        "",
        f"Fringe orientation used downstream: {summary['orientation_source']}.",
        "",
        vesicle_line(summary["vesicles"]),
        "",
        *measured_growth_lines(summary.get("measured_growth")),
        *scorecard_lines(_scorecards(summary)),
        "",
        *claims_lines(summary["actin"]["claims"]),
        "",
        *tip_lines(summary["tip_observations"]),
        "",
        "## Computed numbers against the SI",
        "",
        "| quantity | computed | SI | difference | meaning |",
        "|---|---|---|---|---|",
    ]
    lines += [f"| {q} | {number(c)} | {si} | {d} | {m} |" for q, c, si, d, m in rows]
    lines += ["", "## Figures", ""]
    lines += [f"![{name}]({name})" for name in figures if name.endswith(".png")]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
