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
import os
import shutil
import tempfile
from pathlib import Path

from ..core.errors import UserError

_PACKAGE = Path(__file__).resolve().parents[1]
#: the copy an installed package carries
PACKAGED_ROOT = _PACKAGE / "_root"
#: the repository (source checkout, editable install)
REPOSITORY_ROOT = _PACKAGE.parent
ROOT = PACKAGED_ROOT if (PACKAGED_ROOT / "aircraft").is_dir() else REPOSITORY_ROOT
SYSTEM_FILE_NAME = "systems/whirl-suppression.xml"
#: the folders of a JSBSim root this package uses, in the order of JSBSim's own trees
JSBSIM_DIRS = ("aircraft", "engine", "systems", "scripts", "data_output")
#: the files of a JSBSim root (what the wheel ships: pyproject.toml's package data)
ROOT_FILE_SUFFIXES = (".xml", ".md")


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


def root_files(root: str | Path = ROOT) -> list[Path]:
    """The files of the JSBSim root ``root`` under :data:`JSBSIM_DIRS` (XML and notes), relative to it,
    folder by folder in that order, each sorted."""
    root = Path(root)
    out = []
    for d in JSBSIM_DIRS:
        for path in sorted((root / d).rglob("*")):
            rel = path.relative_to(root)
            if (path.is_file() and path.suffix in ROOT_FILE_SUFFIXES
                    and not any(part.startswith(".") or part == "__pycache__" for part in rel.parts)):
                out.append(rel)
    return out


def copy_root(dest: str | Path, source: str | Path | None = None) -> list[Path]:
    """Copy the JSBSim root ``source`` (default :data:`ROOT`) into the new folder ``dest``: a variant to edit.

    Copies :func:`root_files` (``aircraft/``, ``engine/``, ``systems/``,
    ``scripts/``, ``data_output/``), as files of the user's (writable,
    whatever the installed copy's permissions). ``dest`` must not exist or
    be an empty folder; its parents are created. The copy is made in a
    temporary folder beside ``dest`` and moved into place in one step: an
    interrupted or failed copy leaves no ``dest`` behind.

    Returns
    -------
    list of Path
        The files copied, relative to ``dest``.

    Raises
    ------
    UserError
        ``dest`` is empty, a file, a link, a non-empty folder; ``source`` is not a
        JSBSim root; or the copy failed (full disk, permissions).
    """
    if dest is None or not str(dest).strip():
        raise UserError("init needs the folder to create, got an empty path")
    dest = Path(dest)
    source = Path(source) if source is not None else ROOT
    if not (source / "aircraft").is_dir():
        raise UserError(f"not a JSBSim root directory (no aircraft/ folder): {source}")
    if dest.is_symlink():
        raise UserError(f"{dest} is a symbolic link; init makes a new folder (give the real path)")
    if dest.exists():
        if not dest.is_dir():
            raise UserError(f"{dest} exists and is not a folder; init makes a new folder")
        if any(dest.iterdir()):
            raise UserError(f"{dest} exists and is not empty; init copies the JSBSim root into a new or empty folder")
    files = root_files(source)
    parent = dest.parent if str(dest.parent) else Path(".")
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(dir=parent, prefix=f".{dest.name}.", suffix=".part"))
    except OSError as exc:
        raise UserError(f"cannot create {dest}: {exc.strerror}") from None
    try:
        mask = os.umask(0o022)
        os.umask(mask)
        os.chmod(tmp, 0o777 & ~mask)            # mkdtemp's folder is the owner's alone
        for rel in files:
            (tmp / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(source / rel, tmp / rel)        # contents only: the copy is writable
        if dest.exists():
            dest.rmdir()                        # empty (checked above); rename needs it gone off POSIX
        os.rename(tmp, dest)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise UserError(f"cannot create {dest}: {exc.strerror or exc}") from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return files
