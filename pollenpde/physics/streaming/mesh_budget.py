"""The computed flow's mesh counted before it is made (docs/model.md, part 7): enough
triangles across the tube's radius, and a solve that fits in memory.

Units: µm.
"""

from __future__ import annotations

from ...core.checks import check_positive
from ...core.memory import check_memory
from ..tube import MIN_CELLS_PER_RADIUS

#: Memory of the computed flow (docs/model.md, part 7) per triangle, with SuperLU's factors
#: (measured: 38 kB at a mesh size of 0.2 µm, 46 kB at 0.1 µm), and its triangles per
#: a ℓ / h² (Triangle's quality mesh of the meridian: 3.6–3.8 measured at 0.1–0.4 µm).
BYTES_PER_TRIANGLE = 50_000
TRIANGLES_PER_AREA = 4.0


def flow_mesh_triangles(radius: float, shank_length: float, size: float) -> int:
    """Triangles of the computed flow's mesh of edge `size` (µm), estimated before it is made.

    Raises:
        ValueError: if the mesh leaves fewer than four triangles across the radius, or
            if its solve would need more than half of the memory.
    """
    check_positive("mesh_size", size)
    if size > radius / MIN_CELLS_PER_RADIUS:
        raise ValueError(
            f"mesh_size = {size} µm is too coarse for the tube of radius {radius:.4g} µm: "
            f"the flow needs at least {MIN_CELLS_PER_RADIUS} triangles across the radius, "
            f"mesh_size <= {radius / MIN_CELLS_PER_RADIUS:.4g} µm"
        )
    count = TRIANGLES_PER_AREA * radius * shank_length / size**2
    check_memory(
        f"a flow mesh of about {count:.3g} triangles (mesh_size {size} µm)",
        count * BYTES_PER_TRIANGLE,
    )
    return int(count)
