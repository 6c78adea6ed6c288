"""Names of the ROS interface that pure code needs too (frame ids, the default namespace).

DESIGN.md / REP-105: poses in WORLD_FRAME (ENU); the COM twist in BASE_FRAME; the end-effector
twist in EE_FRAME (the arm is rigid, so ee_link has the body attitude)."""

DEFAULT_NAMESPACE = "/quad"

WORLD_FRAME = "world"
BASE_FRAME = "base_link"
EE_FRAME = "ee_link"
