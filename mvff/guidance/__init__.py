"""Guidance (outer loop): route geometry, MVFF track keeping and collision avoidance, the VFF
baseline, SB-MPC. The navigators built from them are in mvff.navigators.builtins."""
