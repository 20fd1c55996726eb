"""Every reader turns a bad path into a FormatError naming it: missing, a folder, empty, binary junk.

Before, the BVH and Tekscan readers raised a raw FileNotFoundError or
IsADirectoryError, and a text file given as a database got numpy's advice to
unpickle it.
"""

from __future__ import annotations

import pytest

from footsee.database import load_database
from footsee.errors import FormatError
from footsee.io.asf_amc import read_amc, read_asf
from footsee.io.bvh import read_bvh
from footsee.io.padfile import load_pad_recording
from footsee.io.plantar import read_mun104
from footsee.io.tekscan import read_tekscan, read_tekscan_header
from test_io_asf_amc import ASF

READERS = {
    "bvh": read_bvh, "asf": read_asf, "tekscan": read_tekscan, "tekscan header": read_tekscan_header,
    "mun104": read_mun104, "pad file": load_pad_recording, "database": load_database,
}


@pytest.fixture
def skeleton(tmp_path):
    p = tmp_path / "t.asf"
    p.write_bytes(ASF.encode("latin-1"))
    return read_asf(p)


@pytest.mark.parametrize("kind, words", [("missing", "no such file"), ("folder", "is a folder"),
                                         ("empty", ""), ("junk", "")])
def test_bad_paths_are_format_errors(tmp_path, skeleton, kind, words):
    path = {"missing": tmp_path / "absent.x", "folder": tmp_path}.get(kind, tmp_path / f"{kind}.x")
    if kind == "empty":
        path.write_bytes(b"")
    elif kind == "junk":
        path.write_bytes(bytes(range(256)) * 4)
    readers = dict(READERS, amc=lambda p: read_amc(p, skeleton))
    for name, read in readers.items():
        with pytest.raises(FormatError) as exc:
            read(path)
        msg = str(exc.value)
        assert str(path) in msg and words in msg and "\n" not in msg, (name, msg)
        assert "pickle" not in msg, (name, msg)
