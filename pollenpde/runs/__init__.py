"""Run definitions, configuration, storage, observations and the sweep table.

A run definition holds everything that determines a job's result; the
configuration builds it from TOML, storage writes it with the frames, the
observations hold its results against the SI and published measurements.

.. autosummary::
   :nosignatures:

   ~definitions.RunDefinition
   ~definitions.VesicleRun
   ~config.Config
   ~config.load_config
   ~storage.RunStorage
   ~storage.read_run
   ~observations.scorecard
   ~sweep_spec.load_spec
   ~results.claim_settings
"""
