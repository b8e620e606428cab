"""Where the JSBSim files live: the JSBSim root directory (``aircraft/``, ``engine/``, ``systems/``, ``scripts/``,
``data_output/``).

These folders at the top of the repository are the only source
(``data_output/`` holds the output directive for the stock ``jsbsim``
command, where JSBSim keeps its own). An installed package (a wheel, a plain
``pip install .``) carries a copy of them as ``pyjsb_whirl/_root``
(``pyproject.toml`` maps them there), so that it works from any folder; a
source checkout or an editable install has no such copy, and the repository
root is the JSBSim root. ``--root DIR`` (``Config.root``)
selects another root in either case.
"""
from pathlib import Path

_PACKAGE = Path(__file__).resolve().parents[1]
#: the copy an installed package carries
PACKAGED_ROOT = _PACKAGE / "_root"
#: the repository (source checkout, editable install)
REPOSITORY_ROOT = _PACKAGE.parent
ROOT = PACKAGED_ROOT if (PACKAGED_ROOT / "aircraft").is_dir() else REPOSITORY_ROOT
SYSTEM_FILE_NAME = "systems/whirl-suppression.xml"
