"""Reconstruction experiments: scripts that justify choices the paper left open."""
