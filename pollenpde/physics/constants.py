"""The paper's numbers, written once (Kroeger et al., Biophys. J. 97:1822, 2009, and its SI).

Every number here is the SI's (or a published measurement's), with its symbol;
the choices of this implementation sit beside the parameters that use them.
"""

from __future__ import annotations

# --- part 1, the wall ---------------------------------------------------------

#: Vesicles fusing with the apex per minute at 7 µm/min growth (SI, N_V).
VESICLES_PER_MIN = 3939.0
#: Volume of one secretory vesicle in µm³ (SI, V_ol).
VESICLE_VOLUME = 0.0026
#: Surface area of the apex (dome) in µm² (SI, S_A).
APEX_AREA = 415.0
#: Axial growth rate of the tube in µm/min (SI).
GROWTH_RATE_PER_MIN = 7.0
#: The SI's mean net fusion rate N_V V_ves / S_A in µm/min, computed from its
#: three numbers (0.02468); the default R̄ of the wall and the vesicles.
MEAN_FUSION_RATE = VESICLES_PER_MIN * VESICLE_VOLUME / APEX_AREA
#: The same rate as the SI prints it, in µm/min (0.0244; its product is 0.02468).
PRINTED_FUSION_RATE = 0.0244
#: Radii of tip-growing cells in µm, about: fungal hyphae and root hairs from 1 µm,
#: pollen tubes 2–10 µm, algal rhizoids and giant hyphae up to some tens of µm.
TIP_RADIUS = (1.0, 50.0)

# --- part 2, actin --------------------------------------------------------------

#: Rates (β1, β2, γ, μ1, μ2) of the SI (text after eq. 18).
SI_RATES = (0.5, 0.5, 0.1, 1.0, 0.5)
#: Width of the spatial kernel K1(x) = exp(−(x/w)²) (SI eq. 21).
KERNEL_WIDTH = 20.0
#: Value k2 of the angular kernel K2 on its window (SI eq. 20).
KERNEL_STRENGTH = 0.4
#: The SI's fringe time t_i in time steps, read off its Fig. 1C.
SI_FRINGE_STEPS = 10000

# --- part 3, the fringe front -----------------------------------------------------

#: Capillary length L_c of the front's tail in µm (SI).
CAPILLARY_LENGTH = 1.5
#: Actin concentration in µM for the surface-tension estimate (SI).
ACTIN_CONCENTRATION = 10.0
#: Temperature T in K for the surface-tension estimate (SI; room temperature).
TEMPERATURE = 298.0
#: The surface tension the SI reports, in N/m.
SI_SURFACE_TENSION = 4e-5

# --- part 4, the vesicles -----------------------------------------------------------

#: Random close packing of hard spheres: no larger volume fraction exists.
PACKING_LIMIT = 0.64
#: Myosin XI speed limit in µm/s (single molecule, pollen-tube myosin in vitro).
MYOSIN_XI_SPEED = 7.0
