"""MCAP topic and frame names: shared by the writer, the reader's tests and the Foxglove layout."""

from __future__ import annotations

WORLD_FRAME = "world"          # x = east, y = north, z = up, metres from the scenario origin
OWN_SHIP_FRAME = "own_ship"    # x = own ship's bow, y = port, z = up

TOPIC_TF = "/tf"                                   # foxglove.FrameTransform world -> own_ship
TOPIC_SCENE_STATIC = "/mvff/scene/static"          # foxglove.SceneUpdate: route, CA circle, static obstacles
TOPIC_SCENE_SHIPS = "/mvff/scene/ships"            # foxglove.SceneUpdate: own ship and targets, every step
# The past tracks and the own path in two parts each (format 3, `mcap_writer`): the part up to the
# last block boundary, re-sent once per block, and the recent part since then, sent at every update.
# Together, the latest message of each topic is the whole track so far.
TOPIC_SCENE_TRACKS = "/mvff/scene/tracks"          # foxglove.SceneUpdate: past tracks up to the block boundary
TOPIC_SCENE_TRACKS_RECENT = "/mvff/scene/tracks_recent"   # foxglove.SceneUpdate: the tracks since the boundary
TOPIC_PATH = "/mvff/own_ship/path"                 # foxglove.PosesInFrame: own ship's path up to the boundary
TOPIC_PATH_RECENT = "/mvff/own_ship/path_recent"   # foxglove.PosesInFrame: own ship's path since the boundary
TOPIC_FIX = "/mvff/own_ship/fix"                   # foxglove.LocationFix: own ship lat/lon
TOPIC_METRICS = "/mvff/metrics"                    # mvff.RunMetrics protobuf (JSON before format 4): Plot panel values
TOPIC_ORACLE_LOG = "/mvff/oracle"                  # foxglove.Log: one message per oracle violation

METRICS_SCHEMA_NAME = "mvff.RunMetrics"

TOPICS = (
    TOPIC_TF,
    TOPIC_SCENE_STATIC,
    TOPIC_SCENE_SHIPS,
    TOPIC_SCENE_TRACKS,
    TOPIC_SCENE_TRACKS_RECENT,
    TOPIC_PATH,
    TOPIC_PATH_RECENT,
    TOPIC_FIX,
    TOPIC_METRICS,
    TOPIC_ORACLE_LOG,
)
