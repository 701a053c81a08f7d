"""Figures, live views, movies, sweep maps and the report: drawing what it is handed.

Nothing here runs a model: pass the results of the physics and the runs.

.. autosummary::
   :nosignatures:

   figures
   views
   sweep_maps
   tip_figures
   report
"""
