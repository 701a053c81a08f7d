"""The model's physics: the wall, actin, the fringe, the tube, the vesicles and the tip.

Physics draws nothing and knows no run: each part takes its parameter object
and returns arrays, shapes, py-pde fields and summaries as dicts.

.. autosummary::
   :nosignatures:

   constants
   wall
   actin
   growth
   fringe
   tube
   streaming
   vesicles
   tip
"""
