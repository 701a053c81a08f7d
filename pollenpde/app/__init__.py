"""The top layer: the jobs and their registry, the sweep runner and the command line.

.. autosummary::
   :nosignatures:

   jobs
   output
   sweep
   cli
"""
