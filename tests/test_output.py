"""Tests of continuum.io.files: refusal without force, atomic writes, exact CSV round trip."""

import json
import os

import numpy as np
import pytest

from continuum.io.files import atomic_write, prepare_output_dir, read_csv, save_figure, write_csv, write_json


def _no_temp_files(directory):
    return [p.name for p in directory.iterdir() if p.name.endswith(".tmp")]


def test_prepare_creates_nested(tmp_path):
    out = prepare_output_dir(tmp_path / "a" / "b")
    assert out.is_dir() and out.is_absolute()


def test_prepare_accepts_existing_empty(tmp_path):
    (tmp_path / "empty").mkdir()
    assert prepare_output_dir(tmp_path / "empty").is_dir()


def test_prepare_refuses_non_empty_without_force(tmp_path):
    d = tmp_path / "out"
    d.mkdir()
    (d / "old.csv").write_text("x\n1\n")
    with pytest.raises(FileExistsError) as info:
        prepare_output_dir(d)
    msg = str(info.value)
    assert "--force" in msg and "--output" in msg
    # nothing was touched
    assert (d / "old.csv").read_text() == "x\n1\n"


def test_prepare_force_keeps_dir_and_allows_overwrite(tmp_path):
    d = tmp_path / "out"
    d.mkdir()
    (d / "old.csv").write_text("x\n1\n")
    out = prepare_output_dir(d, force=True)
    assert out == d.absolute()
    write_csv(out / "old.csv", {"x": [2.0]})
    cols, _ = read_csv(out / "old.csv")
    assert cols["x"].tolist() == [2.0]


def test_prepare_refuses_file(tmp_path):
    f = tmp_path / "file"
    f.write_text("")
    with pytest.raises(FileExistsError):
        prepare_output_dir(f, force=True)


def test_csv_round_trip_full_precision(tmp_path):
    rng = np.random.default_rng(1)
    t = np.linspace(0.0, 1.0, 37)
    theta = np.exp(rng.normal(size=37)) * 1e-3
    tiny = np.array([5e-324, 1.0 / 3.0, np.pi, -2.5e300] + [0.1] * 33)
    p = write_csv(
        tmp_path / "data.csv",
        {"t_s": t, "theta_t_m2_s2": theta, "misc_1": tiny, "n_1": np.arange(37)},
        comments=["case: test", "two\nlines"],
    )
    cols, comments = read_csv(p)
    assert list(cols) == ["t_s", "theta_t_m2_s2", "misc_1", "n_1"]
    assert np.array_equal(cols["t_s"], t)  # bit-identical
    assert np.array_equal(cols["theta_t_m2_s2"], theta)
    assert np.array_equal(cols["misc_1"], tiny)
    assert np.array_equal(cols["n_1"], np.arange(37))
    assert comments == ["case: test", "two", "lines"]
    lines = p.read_text().splitlines()
    assert lines[0] == "# case: test" and lines[3] == "t_s,theta_t_m2_s2,misc_1,n_1"
    assert _no_temp_files(tmp_path) == []


def test_csv_rejects_ragged_and_bad_names(tmp_path):
    with pytest.raises(ValueError):
        write_csv(tmp_path / "x.csv", {"a": [1.0, 2.0], "b": [1.0]})
    with pytest.raises(ValueError):
        write_csv(tmp_path / "x.csv", {"a,b": [1.0]})
    with pytest.raises(ValueError):
        write_csv(tmp_path / "x.csv", {"a": np.ones((2, 2))})
    assert not (tmp_path / "x.csv").exists()
    assert _no_temp_files(tmp_path) == []


def test_csv_keeps_non_finite(tmp_path):
    p = write_csv(tmp_path / "nf.csv", {"x": [np.nan, np.inf, -np.inf, 1.0]})
    x = read_csv(p)[0]["x"]
    assert np.isnan(x[0]) and x[1] == np.inf and x[2] == -np.inf and x[3] == 1.0


def test_json_numpy_and_refuses_nan(tmp_path):
    p = write_json(tmp_path / "p.json", {"a": np.float64(0.5), "b": np.arange(3), "c": tmp_path})
    obj = json.loads(p.read_text())
    assert obj == {"a": 0.5, "b": [0, 1, 2], "c": str(tmp_path)}
    with pytest.raises(ValueError):
        write_json(tmp_path / "bad.json", {"x": float("nan")})
    assert not (tmp_path / "bad.json").exists()
    assert _no_temp_files(tmp_path) == []


def test_atomic_write_failure_keeps_old_file_and_no_temp(tmp_path):
    target = tmp_path / "keep.txt"
    target.write_text("old")

    def boom(fh):
        fh.write("half")
        raise RuntimeError("crash mid-write")

    with pytest.raises(RuntimeError):
        atomic_write(target, boom)
    assert target.read_text() == "old"
    assert _no_temp_files(tmp_path) == []


def test_atomic_write_permissions_not_private(tmp_path):
    p = write_json(tmp_path / "perm.json", {"x": 1})
    mask = os.umask(0)
    os.umask(mask)
    assert (p.stat().st_mode & 0o777) == (0o666 & ~mask)


def test_save_figure_png(tmp_path):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(2, 2))
    ax = fig.add_subplot()
    ax.plot([0, 1], [0, 1])
    p = save_figure(fig, tmp_path / "f.png", dpi=50)
    assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert _no_temp_files(tmp_path) == []
