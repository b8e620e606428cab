"""Where the JSBSim files live: the repository root is the JSBSim root directory."""
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SYSTEM_FILE_NAME = "systems/whirl-suppression.xml"
