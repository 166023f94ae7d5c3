"""Unit conversions. The core works in nm, minutes and radians; files speak knots and degrees.

Every conversion between the two lives here so the edges are the only place units change.
"""

from __future__ import annotations

import numpy as np

MINUTES_PER_HOUR = 60.0
METRES_PER_NM = 1852.0
# Mean Earth radius in nm for the local flat-earth projection around a scenario origin.
EARTH_RADIUS_NM = 6371008.8 / METRES_PER_NM


def kn_to_nm_per_min(speed_kn):
    return speed_kn / MINUTES_PER_HOUR


def nm_per_min_to_kn(speed_nm_per_min):
    return speed_nm_per_min * MINUTES_PER_HOUR


SECONDS_PER_MINUTE = 60.0


def nm_per_min_to_m_per_s(speed_nm_per_min):
    return speed_nm_per_min * METRES_PER_NM / SECONDS_PER_MINUTE


def min_to_s(t_min):
    return t_min * SECONDS_PER_MINUTE


def s_to_min(t_s):
    return t_s / SECONDS_PER_MINUTE


def m_to_nm(length_m):
    return length_m / METRES_PER_NM


def wrap_pi(angle_rad):
    """Wrap to [-pi, pi)."""
    return (np.asarray(angle_rad) + np.pi) % (2.0 * np.pi) - np.pi


def wrap_180(angle_deg):
    """Wrap to [-180, 180)."""
    return (np.asarray(angle_deg) + 180.0) % 360.0 - 180.0


def compass_deg(angle_rad):
    """Radians clockwise from north to compass degrees in [0, 360).

    A tiny negative angle modulo 360 rounds to exactly 360.0 in floating point; fold it to 0.
    """
    deg = np.degrees(np.asarray(angle_rad)) % 360.0
    return np.where(deg >= 360.0, 0.0, deg)


def course_to_velocity(course_deg, speed_kn):
    """(north, east) velocity in nm/min from a compass course and a speed in knots."""
    course_rad = np.radians(np.asarray(course_deg, dtype=float))
    speed = np.asarray(speed_kn, dtype=float) / MINUTES_PER_HOUR
    return np.stack([speed * np.cos(course_rad), speed * np.sin(course_rad)], axis=-1)


def body_to_ne_velocity(heading_deg, surge, sway):
    """(north, east) velocity over ground from body-fixed surge (forward) and sway (starboard),
    in the units of surge and sway. Body y points to starboard: (-sin psi, cos psi) in north-east."""
    psi = np.radians(np.asarray(heading_deg, dtype=float))
    u = np.asarray(surge, dtype=float)
    v = np.asarray(sway, dtype=float)
    return u * np.cos(psi) - v * np.sin(psi), u * np.sin(psi) + v * np.cos(psi)


def latlon_to_ne_nm(lat_deg, lon_deg, origin_lat_deg, origin_lon_deg):
    """Local flat-earth (equirectangular) projection about an origin: (north_nm, east_nm).

    Adequate for encounters spanning tens of nautical miles away from the poles.
    """
    lat = np.radians(np.asarray(lat_deg, dtype=float))
    lon = np.radians(np.asarray(lon_deg, dtype=float))
    lat0 = np.radians(origin_lat_deg)
    lon0 = np.radians(origin_lon_deg)
    dlon = (lon - lon0 + np.pi) % (2.0 * np.pi) - np.pi
    north = (lat - lat0) * EARTH_RADIUS_NM
    east = dlon * np.cos(lat0) * EARTH_RADIUS_NM
    return north, east


def ne_nm_to_latlon(north_nm, east_nm, origin_lat_deg, origin_lon_deg):
    """Inverse of latlon_to_ne_nm: (lat_deg, lon_deg)."""
    lat0 = np.radians(origin_lat_deg)
    lat = np.degrees(lat0 + np.asarray(north_nm, dtype=float) / EARTH_RADIUS_NM)
    lon = origin_lon_deg + np.degrees(np.asarray(east_nm, dtype=float) / (EARTH_RADIUS_NM * np.cos(lat0)))
    return lat, (lon + 180.0) % 360.0 - 180.0
