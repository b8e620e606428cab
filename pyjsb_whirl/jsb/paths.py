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


def find_input(path: str | Path, root: str | Path | None = None) -> Path:
    """A file the user named (a script, a reset, an aircraft definition), found where it is meant.

    ``path`` as given when it exists (relative to the working folder, or
    absolute): a file in the working folder wins. Otherwise a relative path
    is looked up in the JSBSim root ``root`` (default :data:`ROOT`, the one
    the package ships), so that the repository paths the documentation uses
    (``scripts/whirl12_v38.xml``) work from any folder. When neither has it,
    ``path`` comes back as given, for the caller to report as missing
    (:func:`not_found`).
    """
    given = Path(path)
    if given.exists() or given.is_absolute():
        return given
    shipped = Path(root if root is not None else ROOT) / given
    return shipped if shipped.exists() else given


def not_found(what: str, path: str | Path, root: str | Path | None = None) -> str:
    """The message for a file :func:`find_input` found nowhere: where it was looked for."""
    given = Path(path)
    if given.is_absolute():
        return f"{what} not found: {given}"
    return (f"{what} not found: {given} (neither in the working folder {Path.cwd()} "
            f"nor in the JSBSim root {Path(root if root is not None else ROOT)})")
