"""Limits that refuse a run before it would hang."""

#: Most time steps (or stored frames) a run may take: 1e8 steps of a small grid take
#: about an hour.
MAX_STEPS = 10**8
