"""Figures of a sweep: each output against each swept key, the regime map, the claims map."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ..physics.constants import PACKING_LIMIT
from ..physics.vesicles import JAMMED
from ..runs.observations import SI_CLAIMS, si_claims
from ..runs.results import FINISHED, NOT_SWEPT, claim_settings, value_label, value_order

#: Small type for a sweep's grid of panels, in force while the axes are made and
#: labelled (restyling each axis afterwards makes its ticks anew: a third of the time).
PANEL_STYLE: dict[Any, str] = {  # (Any: the keys are matplotlib's rc names)
    "axes.titlesize": "small",
    "axes.labelsize": "small",
    "xtick.labelsize": "x-small",
    "ytick.labelsize": "x-small",
}


def plot_sweep(out: Path, parameters: list[str], rows: list[dict]) -> list[Path]:
    """One figure per swept parameter: every numeric output against it (finished points)."""
    import matplotlib.pyplot as plt

    finished = [row for row in rows if row["status"] in FINISHED]
    skip = {"point", "status", "error", "fingerprint", *parameters}
    outputs = [key for key in dict.fromkeys(k for row in finished for k in row) if key not in skip]
    paths = []
    for parameter in parameters:
        numeric = [row for row in finished if isinstance(row.get(parameter), (int, float))]
        if numeric and outputs:
            path = out / f"sweep_{parameter.replace('.', '_')}.png"
            with plt.rc_context(PANEL_STYLE):
                fig = _panels(parameter, sorted(numeric, key=lambda row: row[parameter]), outputs)
            fig.savefig(path, dpi=90)
            plt.close(fig)
            paths.append(path)
    return paths


def _panels(parameter: str, rows: list[dict], outputs: list[str]):
    """A grid of panels, each output against `parameter`, at most five ticks an axis.

    The margins are fixed in inches: constrained layout measured every tick label
    twice, 1.9–2.6 s of a vesicle sweep's 30 panels (now 0.8–1.1 s with the drawing).
    """
    import matplotlib.pyplot as plt

    columns = min(5, len(outputs))
    lines = math.ceil(len(outputs) / columns)
    width, height = 3 * columns, 2.4 * lines
    fig, axes = plt.subplots(lines, columns, figsize=(width, height), squeeze=False)
    fig.subplots_adjust(left=0.6 / width, right=1 - 0.15 / width, bottom=0.45 / height,
                        top=1 - 0.3 / height, wspace=0.4, hspace=0.55)  # fmt: skip
    for ax, output in zip(axes.flat, outputs):
        points = [(row[parameter], row[output]) for row in rows
                  if isinstance(row.get(output), (int, float))]  # fmt: skip
        ax.plot(*zip(*points), "o-", ms=4)
        ax.locator_params(nbins=4)
        ax.set_xlabel(parameter)
        ax.set_title(output)
    for ax in list(axes.flat)[len(outputs) :]:
        ax.axis("off")
    return fig


def save_regime_map(path, rows) -> str:
    """Where each SI claim holds over the Péclet and the supply number.

    One row of panels per geometry and backward speed, one column per claim.
    A point whose clear zone is jammed (largest φ within 1 % of the packing
    limit) has a black edge; points with no steady state (the supply cannot
    meet the secretion) are counted in the panel title.

    Args:
        path: PNG file to write.
        rows: Rows of a vesicle sweep (``results.csv``) with ``peclet``,
            ``supply_number`` and the job's numbers.
    """
    import matplotlib.pyplot as plt

    def group(row):
        speed = row.get("vesicles.backward_speed")
        geometry = row.get("vesicles.geometry", "cartesian")
        return geometry if speed is None else f"{geometry}, v_b = {speed:g} µm/s"

    groups = list(dict.fromkeys(group(row) for row in rows))
    claims = SI_CLAIMS
    fig, axes = plt.subplots(len(groups), len(claims), squeeze=False,
                             figsize=(4.5 * len(claims), 3.6 * len(groups)),
                             layout="constrained")  # fmt: skip
    for axes_row, name in zip(axes, groups):
        chosen = [row for row in rows if group(row) == name]
        done = [row for row in chosen if row["status"] in FINISHED]
        failed = sum(row["status"] == "failed" for row in chosen)
        for ax, claim in zip(axes_row, claims):
            for row in done:
                holds = si_claims(row)[claim]
                color, marker = ("tab:green", "o") if holds else ("tab:red", "s")
                jammed = row["max_volume_fraction"] > JAMMED * PACKING_LIMIT
                ax.scatter(row["peclet"], row["supply_number"], s=60, c=color, marker=marker,
                           edgecolors="k" if jammed else "none", linewidths=1.5)  # fmt: skip
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("Péclet number v_f a / D")
            ax.set_ylabel(f"{name}\nsupply number ρ_s V_ves v_f / R̄", fontsize="small")
            if failed:
                ax.text(0.02, 0.02, f"{failed} of {len(chosen)} without a steady state",
                        transform=ax.transAxes, fontsize="x-small")  # fmt: skip
    for ax, claim in zip(axes[0], claims):
        ax.set_title(claim)
    fig.suptitle("green circle: the SI's claim holds; red square: it does not; "
                 "black edge: jammed at packing", fontsize="small")  # fmt: skip
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path.name


def save_claims_map(path, rows) -> str:
    """How many of the SI's actin claims hold over L and ξ̄, one panel per grid.

    Each cell is the mean over the seeds of the claims held (of the eight of
    :func:`~pollenpde.runs.observations.actin_claims`); its label lists, by number,
    the claims that hold in every seed (:func:`~pollenpde.runs.results.claim_settings`).

    Args:
        path: PNG file to write.
        rows: Rows of an actin sweep (``results.csv``) with ``actin.length``,
            ``actin.noise_mean``, the grid keys and ``claims_held``.
    """
    import matplotlib.pyplot as plt

    keys = ("actin.num_x", "actin.num_theta", "actin.noise_mean", "actin.length")
    names, settings = claim_settings(rows, keys)
    grids = list(dict.fromkeys(tuple(setting[:2]) for setting, _, _ in settings))
    noises = sorted({setting[2] for setting, _, _ in settings}, key=value_order)
    lengths = sorted({setting[3] for setting, _, _ in settings}, key=value_order)
    fig, axes = plt.subplots(1, len(grids), squeeze=False, figsize=(4.2 * len(grids) + 1, 4),
                             layout="constrained")  # fmt: skip
    for ax, grid in zip(axes[0], grids):
        held = np.full((len(noises), len(lengths)), np.nan)
        for (*cells, noise, length), counts, always in settings:
            if tuple(cells) != grid:
                continue
            i, j = noises.index(noise), lengths.index(length)
            held[i, j] = np.mean(counts)
            numbers = ",".join(str(names.index(name) + 1) for name in always)
            ax.text(j, i, f"{held[i, j]:.1f}\n{numbers or '–'}", ha="center", va="center",
                    fontsize=7)  # fmt: skip
        image = ax.imshow(held, origin="lower", cmap="viridis", vmin=0, vmax=len(names),
                          aspect="auto")  # fmt: skip
        ax.set_xticks(range(len(lengths)), [value_label(v) for v in lengths])
        ax.set_yticks(range(len(noises)), [value_label(v) for v in noises])
        ax.set_xlabel("L (length units)")
        ax.set_ylabel("noise mean ξ̄")
        ax.set_title(f"grid {value_label(grid[0])} × {value_label(grid[1])}", fontsize="small")
    fig.colorbar(image, ax=axes[0, -1], label="claims held (mean over seeds)")
    legend = "; ".join(f"{k + 1}: {name}" for k, name in enumerate(names))
    fig.suptitle(f"numbers: claims held in every seed — {legend}", fontsize=6, wrap=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path.name


#: The columns of a tip sweep that :func:`save_tip_map` draws, with their labels: under
#: the orthogonal step, and under the wall's mechanics (whose radius is predicted).
TIP_OUTPUTS = {
    "apex_curvature_times_radius": "κ₀ a",
    "dome_length_over_radius": "dome length / a",
    "growth_rate_per_min": "v_g (µm/min)",
}
MECHANICAL_TIP_OUTPUTS = {
    "radius": "a (µm)",
    "apex_curvature_times_radius": "κ₀ a",
    "length_99_over_radius": "L99 / a",
    "growth_rate_per_min": "v_g (µm/min)",
}
#: The swept keys that colour a tip map's points, and that mark them, first found first.
TIP_COLOURS = ("tip.fluidity_width", "vesicles.fringe_distance")
TIP_MARKERS = ("vesicles.fringe_distance", "vesicles.backward_speed")
#: The legend's name of each key.
TIP_KEY_NAMES = {
    "tip.fluidity_width": "w_Φ",
    "vesicles.fringe_distance": "d_F",
    "vesicles.backward_speed": "v_b",
}


def _tip_legend_keys(rows) -> tuple[str | None, str | None]:
    """(the key that colours a tip map, the key that marks it): the first swept of
    :data:`TIP_COLOURS`, then the first other swept of :data:`TIP_MARKERS`."""
    swept = [key for key in (*TIP_COLOURS, *TIP_MARKERS) if any(key in row for row in rows)]
    colour = next((key for key in TIP_COLOURS if key in swept), None)
    marker = next((key for key in TIP_MARKERS if key in swept and key != colour), None)
    return colour, marker


def _tip_legend_value(row, key):
    """The value of `key` by which a row is coloured or marked ("Φ ∝ R" for the
    deposition's fluidity, which has no w_Φ)."""
    if key == "tip.fluidity_width" and row.get("tip.fluidity_profile") == "deposition":
        return "Φ ∝ R"
    return row.get(key)


def tip_zone_label(row) -> str:
    """The fusion zone of a tip sweep's row, with its position and width where they count."""
    zone = row.get("tip.fusion_zone", "as configured")
    width, position = row.get("tip.fusion_width"), row.get("tip.fusion_position")
    if zone == "apex":
        return f"apex\nw = {value_label(width)}"
    if zone == "annulus":
        return f"annulus\ns₀ = {value_label(position)}, w = {value_label(width)}"
    return str(zone)


def save_tip_map(path, rows) -> str:
    """κ₀a, the dome length / a (or under the mechanics a, κ₀a, L99/a) and v_g of a tip
    sweep by fusion zone (parts 5 and 6).

    Colour: w_Φ if swept, else the fringe distance d_F; marker: d_F or the backward
    speed; hollow: a wall that part 1 cannot build (``wall_physical`` 0); dashed: the
    SI's dome (the rows' ``*_reference`` columns). Points whose tip does not exist (or whose
    solver failed) are counted above each zone by their reason.

    Args:
        path: PNG file to write.
        rows: Rows of a tip sweep (``results.csv``).
    """
    import matplotlib.pyplot as plt

    zones = list(dict.fromkeys(tip_zone_label(row) for row in rows))
    finished = [row for row in rows if row["status"] in FINISHED]
    mechanical = any("length_99_over_radius" in row for row in finished)
    outputs = MECHANICAL_TIP_OUTPUTS if mechanical else TIP_OUTPUTS
    reference = {key: finished[0][f"{key}_reference"] for key in outputs
                 if finished and f"{key}_reference" in finished[0]}  # fmt: skip
    colour_key, marker_key = _tip_legend_keys(rows)
    shades = sorted({_tip_legend_value(row, colour_key) for row in rows} - {None}, key=value_order)
    kinds = sorted({_tip_legend_value(row, marker_key) for row in rows} - {None}, key=value_order)
    markers = dict(zip(kinds, "os^vD"))
    colours = dict(zip(shades, plt.get_cmap("viridis")(np.linspace(0, 0.9, len(shades)))))
    fig, axes = plt.subplots(len(outputs), 1, figsize=(1.3 * len(zones) + 2, 2.5 * len(outputs)),
                             sharex=True, layout="constrained")  # fmt: skip

    def jitter(row):  # the colours side by side within a zone (none swept: 0)
        shade = _tip_legend_value(row, colour_key)
        place = shades.index(shade) if shade in shades else 0
        return 0.08 * (place - (len(shades) - 1) / 2) if shades else 0.0

    for ax, (key, label) in zip(axes, outputs.items()):
        for row in finished:
            if key not in row:
                continue
            colour = colours.get(_tip_legend_value(row, colour_key), "k")
            physical = row.get("wall_physical", 1) != 0
            ax.scatter(zones.index(tip_zone_label(row)) + jitter(row), row[key], s=40,
                       edgecolors=colour, facecolors=colour if physical else "none",
                       marker=markers.get(_tip_legend_value(row, marker_key), "o"))  # fmt: skip
        if key in reference:
            ax.axhline(reference[key], color="0.5", ls="--", lw=1, label="SI dome")
        ax.set_ylabel(label)
    for index, zone in enumerate(zones):
        failed = [row.get("reason") or "other" for row in rows
                  if tip_zone_label(row) == zone and row["status"] == "failed"]  # fmt: skip
        if failed:
            counts = {reason: failed.count(reason) for reason in dict.fromkeys(failed)}
            text = "\n".join(f"{count} {reason}" for reason, count in counts.items())
            axes[0].text(index, 1.02, text, transform=axes[0].get_xaxis_transform(),
                         ha="center", va="bottom", fontsize=6, color="tab:red")  # fmt: skip
    axes[-1].set_xticks(range(len(zones)), zones, fontsize=7)

    def name(key, value):  # ("Φ ∝ R" names itself)
        return value if isinstance(value, str) else f"{TIP_KEY_NAMES.get(key, key)} = {value:g}"

    handles = [plt.Line2D([], [], ls="", marker="o", color=colour, label=name(colour_key, v))
               for v, colour in colours.items()]  # fmt: skip
    handles += [plt.Line2D([], [], ls="", marker=marker, color="0.3", label=name(marker_key, v))
                for v, marker in markers.items()]  # fmt: skip
    axes[-1].legend(handles=handles, fontsize=6, loc="upper left", ncols=2)
    if reference:
        axes[0].legend(fontsize=6, loc="lower right")
    hollow = "hollow: not a physical wall; " if mechanical else ""
    fig.suptitle(f"the self-consistent tip by fusion zone ({hollow}red: points without a tip)",
                 fontsize="small")  # fmt: skip
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path.name


#: The cargo map's panels: a sweep row's key, its label, and the observed range (low,
#: high; None: open) that the panel shades (:func:`save_cargo_map`).
CARGO_PANELS = {
    "cargo_corridor_width": ("cargo's backward corridor (µm)", (1.0, 3.0)),
    "clear_zone_over_shank": ("V: clear zone / shank density", (1.0, None)),
    "apex_over_peak": ("apex / peak density in the dome", (None, 0.8)),
    "bound_fraction": ("bound fraction of the cargo", (None, None)),
}


def cargo_setting(row) -> str:
    """A cargo sweep's layout of one row: the core radius r_c and the cortex's width w_c
    as swept (``a/2`` and ``a − r_c``: swept as none, their defaults; a key not swept
    reads :data:`~pollenpde.runs.results.NOT_SWEPT`)."""

    def label(key, default):
        if key not in row:
            return NOT_SWEPT
        return default if row[key] is None else value_label(row[key])

    core = label("vesicles.core_radius", "a/2")
    return f"r_c = {core}, w_c = {label('vesicles.cortex_width', 'a − r_c')}"


def save_cargo_map(path, rows) -> str:
    """The cargo's corridor, V, apex and bound fraction of a bound-and-free sweep against
    k_on/k_off, one line per bundle layout (r_c, w_c), the observed ranges shaded (the
    corridor of vSTICS, a V, a depleted apex). A jammed tube (largest φ within 1 % of
    packing: its numbers are those of a tube that cannot carry its supply) is hollow.

    Args:
        path: PNG file to write.
        rows: Rows of a vesicle sweep with ``binding = "actin"`` (``results.csv``), with
            the runs' ``binding_rate`` and ``unbinding_rate``.
    """
    import matplotlib.pyplot as plt

    done = [row for row in rows if row["status"] in FINISHED and "bound_fraction" in row]

    def ratio(row):  # (the run's own rates, from its summary)
        return row["binding_rate"] / row["unbinding_rate"]

    settings = list(dict.fromkeys(cargo_setting(row) for row in done))
    fig, axes = plt.subplots(1, len(CARGO_PANELS), figsize=(3.6 * len(CARGO_PANELS), 3.4),
                             layout="constrained")  # fmt: skip
    for ax, (key, (label, (low, high))) in zip(axes, CARGO_PANELS.items()):
        for setting, colour in zip(settings, plt.get_cmap("tab10")(np.arange(10) % 10)):
            line = sorted((ratio(row), row[key], row.get("jammed", 0) == 1) for row in done
                          if cargo_setting(row) == setting and key in row)  # fmt: skip
            if not line:
                continue
            x, y, jammed = map(np.array, zip(*line))
            ax.plot(x, y, "-", color=colour, label=setting)
            ax.scatter(x, y, s=22, edgecolors=colour, zorder=3,
                       facecolors=[("none" if j else colour) for j in jammed])  # fmt: skip
        bottom, top = ax.get_ylim()
        if low is not None or high is not None:  # (shaded without rescaling the axis)
            ax.axhspan(bottom if low is None else low, top if high is None else high,
                       color="tab:green", alpha=0.15, lw=0)  # fmt: skip
            ax.set_ylim(min(bottom, low or bottom), max(top, high or top))
        ax.set_xscale("log")
        ax.set_xlabel("k_on / k_off")
        ax.set_title(label, fontsize="small")
    failed = sum(row["status"] == "failed" for row in rows)
    axes[0].legend(fontsize=6)
    fig.suptitle("bound and free cargo (part 9): green, the observed range; hollow, jammed"
                 + (f"; {failed} points failed" if failed else ""), fontsize="small")  # fmt: skip
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path.name
