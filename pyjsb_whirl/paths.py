"""Where the JSBSim files live: the repository root is the JSBSim root directory."""
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SYSTEM_FILE_NAME = "systems/whirl-suppression.xml"
