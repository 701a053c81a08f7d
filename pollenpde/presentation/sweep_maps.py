"""Figures of a sweep: each output against each swept key, the regime map, the claims map."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..physics.constants import PACKING_LIMIT
from ..physics.vesicles import JAMMED
from ..runs.observations import SI_CLAIMS, si_claims
from ..runs.results import FINISHED, claim_settings, value_label, value_order


def plot_sweep(out: Path, parameters: list[str], rows: list[dict]) -> list[Path]:
    """One figure per swept parameter: every numeric output against it (finished points)."""
    import matplotlib.pyplot as plt

    finished = [row for row in rows if row["status"] in FINISHED]
    skip = {"point", "status", "error", "fingerprint", *parameters}
    outputs = [key for key in dict.fromkeys(k for row in finished for k in row) if key not in skip]
    paths = []
    for parameter in parameters:
        numeric = [row for row in finished if isinstance(row.get(parameter), (int, float))]
        if not numeric or not outputs:
            continue
        columns = min(5, len(outputs))
        lines = math.ceil(len(outputs) / columns)
        fig, axes = plt.subplots(
            lines, columns, figsize=(3 * columns, 2.4 * lines), layout="constrained", squeeze=False
        )
        order = sorted(numeric, key=lambda row: row[parameter])
        for ax, output in zip(axes.flat, outputs):
            pairs = [(row[parameter], row[output]) for row in order if output in row]
            ax.plot(*zip(*pairs), "o-", ms=4)
            ax.set_xlabel(parameter, fontsize="small")
            ax.set_title(output, fontsize="small")
            ax.tick_params(labelsize="x-small")
        for ax in list(axes.flat)[len(outputs) :]:
            ax.axis("off")
        path = out / f"sweep_{parameter.replace('.', '_')}.png"
        fig.savefig(path, dpi=90)
        plt.close(fig)
        paths.append(path)
    return paths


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
