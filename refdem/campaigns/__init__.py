"""Campaigns of biaxial runs: the sweep-file format (:mod:`~refdem.campaigns.sweep_file`) and
the scheduler that runs many cells (:mod:`~refdem.campaigns.scheduler`)."""
