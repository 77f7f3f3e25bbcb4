"""Campaigns of biaxial runs: the sweep-file format (:mod:`~refdem.campaigns.sweep_file`)."""
