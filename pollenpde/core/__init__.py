"""The lowest layer: parameter metadata, value checks, the memory guard, the version.

Nothing here knows a model, a grid or a run.

.. autosummary::
   :nosignatures:

   ~parameters.parameter
   ~parameters.validate
   ~parameters.describe
   ~checks.check_positive
   ~memory.check_memory
"""
