"""The JSBSim files follow stock JSBSim's conventions (``aircraft/c172x``).

Every engine, system, reset and script file opens with a ``<fileheader>``
(author, file creation date, version, description), as JSBSim's own aircraft
files do.
"""
import datetime
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: engine, system and script files, and every aircraft folder's files (definition, resets)
HEADED = sorted([*(REPO / "engine").glob("*.xml"), *(REPO / "systems").glob("*.xml"),
                 *(REPO / "scripts").glob("*.xml"), *(REPO / "aircraft").glob("*/*.xml")])


def test_the_file_list_is_not_empty():
    names = {p.name for p in HEADED}
    assert {"whirl12_motor.xml", "whirl-suppression.xml", "reset00.xml", "whirl12_v50.xml"} <= names


@pytest.mark.parametrize("path", HEADED, ids=lambda p: str(p.relative_to(REPO)))
def test_fileheader(path):
    root = ET.parse(path).getroot()
    header = root.find("fileheader")
    assert header is not None, f"{path.name}: no <fileheader>"
    assert root[0] is header, f"{path.name}: <fileheader> is not the first element"
    for tag in ("author", "filecreationdate", "version", "description"):
        el = header.find(tag)
        assert el is not None and (el.text or "").strip(), f"{path.name}: empty or missing <{tag}>"
    datetime.date.fromisoformat(header.findtext("filecreationdate").strip())
