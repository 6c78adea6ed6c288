"""tests/ros: make ros_helpers and pd_controller importable (--import-mode=importlib)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
