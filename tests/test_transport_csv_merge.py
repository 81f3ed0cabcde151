"""The transport benchmarks' CSV merges keep the rows they do not replace byte for byte
(benchmarks/transport_families.py merge_rows, benchmarks/transport_critical_sizes.py merge_points):
the file's own columns and line ending, a rerun of a key replacing only its row.
"""

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))

import transport_critical_sizes  # noqa: E402
import transport_families  # noqa: E402


@pytest.mark.parametrize("eol", ["\r\n", "\n"])
def test_merge_rows_keeps_other_rows_byte_for_byte(tmp_path, eol):
    path = tmp_path / "rows.csv"
    old = ["dim,phi,e,value", "2,0.1,0.8,1.2345678901234567", "3,0.1,0.6,-7.5", "3,0.2,0.9,"]
    path.write_bytes(eol.join(old).encode() + eol.encode())
    # a new key, with a column the file does not have (dropped), then a rerun of an existing key
    transport_families.merge_rows(path, {"dim": 3, "phi": 0.1, "e": 0.7, "value": 2.0, "extra": 9}, ("dim", "phi", "e"))
    transport_families.merge_rows(path, {"dim": 3, "phi": 0.1, "e": 0.6, "value": -8.0}, ("dim", "phi", "e"))
    lines = path.read_bytes().decode().split(eol)
    assert lines[-1] == ""
    assert lines[:-1] == [old[0], old[1], "3,0.1,0.6,-8.0", "3,0.1,0.7,2.0", old[3]]


def test_merge_points_replaces_only_its_point(tmp_path):
    path = tmp_path / "critical.csv"
    head = "mode,dim,phi,e,boxes,projection,lc_dsmc"
    kept = ["shear,3,0.1,0.7,16 18 20 22,,19.102317558022104", "heat,3,0.1,0.7,24 28 32 36,lun,32.36603209514331"]
    path.write_bytes(("\r\n".join([head, *kept, "shear,3,0.1,0.5,14 16,,15.0"]) + "\r\n").encode())
    new = [{"mode": "heat", "dim": 3, "phi": 0.1, "e": 0.5, "boxes": "18 21", "projection": "lun", "lc_dsmc": 24.9},
           {"mode": "shear", "dim": 3, "phi": 0.1, "e": 0.5, "boxes": "14 16 18", "projection": "", "lc_dsmc": 15.6}]
    transport_critical_sizes.merge_points(path, new, (3, 0.1, 0.5))
    lines = path.read_bytes().decode().split("\r\n")
    assert lines[:-1] == [head, "shear,3,0.1,0.5,14 16 18,,15.6", "heat,3,0.1,0.5,18 21,lun,24.9", *kept]
