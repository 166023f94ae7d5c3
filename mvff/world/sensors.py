"""Placeholder until the sensor model lands."""
from __future__ import annotations


def build_sensors(scenarios, dt_min):
    return None
