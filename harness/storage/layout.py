"""The Foxglove layout for run recordings (reports/foxglove_layout.json is generated from here).

Written in the layout-file format that Foxglove's and Lichtblick's "Import layout from file"
read: `configById` (panel id "Type!name" -> panel config) and a mosaic `layout` tree. Panel
type ids: 3D, Plot, map (Map), RosOut (Log), RawMessages.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from mvff.units import METRES_PER_NM

from harness.atomic_files import write_text_atomic
from harness.storage.topics import (
    OWN_SHIP_FRAME,
    TOPIC_FIX,
    TOPIC_METRICS,
    TOPIC_ORACLE_LOG,
    TOPIC_PATH,
    TOPIC_PATH_RECENT,
    TOPIC_SCENE_SHIPS,
    TOPIC_SCENE_STATIC,
    TOPIC_SCENE_TRACKS,
    TOPIC_SCENE_TRACKS_RECENT,
    TOPIC_TF,
    WORLD_FRAME,
)

# A 20 nm square grid of 1 nm cells around the origin, and a top-down camera 12 nm out.
GRID_SIZE_M = 20 * METRES_PER_NM
CAMERA_DISTANCE_M = 12 * METRES_PER_NM


def _series(field: str, label: str) -> dict[str, Any]:
    return {"value": f"{TOPIC_METRICS}.{field}", "enabled": True, "timestampMethod": "receiveTime", "label": label}


def foxglove_layout() -> dict[str, Any]:
    three_d = {
        "followTf": OWN_SHIP_FRAME,
        # follow-position keeps north up while the view moves with the ship (a chart view).
        "followMode": "follow-position",
        "cameraState": {
            "perspective": False, "distance": CAMERA_DISTANCE_M, "phi": 0, "thetaOffset": 0,
            "target": [0, 0, 0], "targetOffset": [0, 0, 0], "targetOrientation": [0, 0, 0, 1],
            "fovy": 45, "near": 1, "far": 500000,
        },
        "scene": {"enableStats": False, "transforms": {"showLabel": False}},
        "transforms": {f"frame:{WORLD_FRAME}": {"visible": False}, f"frame:{OWN_SHIP_FRAME}": {"visible": False}},
        "topics": {
            TOPIC_SCENE_STATIC: {"visible": True},
            TOPIC_SCENE_SHIPS: {"visible": True},
            TOPIC_SCENE_TRACKS: {"visible": True},
            TOPIC_SCENE_TRACKS_RECENT: {"visible": True},
            TOPIC_PATH: {"visible": False, "type": "line", "lineWidth": 20},
            TOPIC_PATH_RECENT: {"visible": False, "type": "line", "lineWidth": 20},
        },
        "layers": {
            "nm-grid": {
                "visible": True, "frameLocked": True, "label": "1 nm grid", "instanceId": "nm-grid",
                "layerId": "foxglove.Grid", "frameId": WORLD_FRAME, "size": GRID_SIZE_M, "divisions": 20,
                "lineWidth": 1, "color": "#248eff55", "position": [0, 0, 0], "rotation": [0, 0, 0], "order": 1,
            }
        },
    }
    plot = {
        "paths": [
            _series("nearest_distance_nm", "distance to nearest target [nm]"),
            _series("nearest_dcpa_nm", "DCPA nearest [nm]"),
            _series("nearest_tcpa_min", "TCPA nearest [min]"),
            _series("rudder_deg", "rudder [deg]"),
        ],
        "showXAxisLabels": True, "showYAxisLabels": True, "showLegend": True, "legendDisplay": "floating",
        "showPlotValuesInLegend": True, "isSynced": True, "xAxisVal": "timestamp", "sidebarDimension": 240,
    }
    steering = {
        **plot,
        "paths": [_series("psi_d_deg", "psi_d [deg]"), _series("heading_deg", "heading [deg]"),
                  _series("psi_ca_deg", "psi_ca [deg]"), _series("mode_code", "mode (0 TK, 1 ESC, 2 CA, 3 END)")],
    }
    # Speed over ground against the surge (through the water) and the navigator's speed command
    # (SB-MPC's propulsion factors; null, so not drawn, where there is none).
    speed = {
        **plot,
        "paths": [_series("speed_over_ground_kn", "speed over ground [kn]"), _series("surge_kn", "surge [kn]"),
                  _series("speed_cmd_kn", "speed command [kn]")],
    }
    config_by_id = {
        "3D!mvff": three_d,
        "Plot!cpa": plot,
        "Plot!steering": steering,
        "Plot!speed": speed,
        "map!mvff": {"layer": "map", "followTopic": TOPIC_FIX, "disabledTopics": [], "topicColors": {}, "zoomLevel": 11},
        "RosOut!oracle": {"topicToRender": TOPIC_ORACLE_LOG, "minLogLevel": 1, "searchTerms": []},
        "RawMessages!metrics": {"topicPath": TOPIC_METRICS, "diffEnabled": False, "diffMethod": "custom",
                                "diffTopicPath": "", "showFullMessageForDiff": False},
    }
    layout = {
        "direction": "row",
        "first": "3D!mvff",
        "second": {
            "direction": "column",
            "first": {"direction": "row", "first": "Plot!cpa",
                      "second": {"direction": "row", "first": "Plot!steering", "second": "Plot!speed",
                                 "splitPercentage": 50},
                      "splitPercentage": 34},
            "second": {
                "direction": "column",
                "first": "map!mvff",
                "second": {"direction": "row", "first": "RosOut!oracle", "second": "RawMessages!metrics",
                           "splitPercentage": 50},
                "splitPercentage": 50,
            },
            "splitPercentage": 40,
        },
        "splitPercentage": 55,
    }
    return {
        "configById": config_by_id,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1},
        "layout": layout,
    }


def layout_json() -> str:
    return json.dumps(foxglove_layout(), indent=2) + "\n"


def write_foxglove_layout(path: str | Path) -> Path:
    path = Path(path)
    write_text_atomic(path, layout_json())
    return path


# Topics the layout refers to (the tests check each is written by mcap_writer).
LAYOUT_TOPICS = (TOPIC_TF, TOPIC_SCENE_STATIC, TOPIC_SCENE_SHIPS, TOPIC_SCENE_TRACKS, TOPIC_SCENE_TRACKS_RECENT,
                 TOPIC_PATH, TOPIC_PATH_RECENT, TOPIC_FIX,
                 TOPIC_METRICS, TOPIC_ORACLE_LOG)
