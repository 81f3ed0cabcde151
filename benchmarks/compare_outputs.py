"""Check that a change of the code (a refactoring, a move of modules) changes nothing a user sees.

It runs every scene of ``granular-cooling list`` (``python -m cases.cli run SCENE``) and every
figure case (``python -m cases.fig1_restitution`` ... ``python -m cases.steel_monolayer``)
through their COMMAND LINES only, in a subprocess with this interpreter (``sys.executable``),
the inherited environment (PYTHONPATH included) and the checkout as the working directory,
so it works on the old and on the new layout of the package alike. It keeps the CSV files each
run writes (``statistics.csv`` of a field scene, ``cooling.csv`` of a homogeneous one, every
CSV of a figure case), the field scenes' ``checkpoint.npz`` (the final fields) and the
``params.json`` files, and writes ``manifest.json`` with the exact command of every run, its
wall time and the sha256 of every file.

Use::

    # on the tree BEFORE the change (e.g. a clean worktree of the commit before it):
    python benchmarks/compare_outputs.py record output/compare_before
    # on the tree AFTER the change, with the same commands as before:
    python benchmarks/compare_outputs.py record output/compare_after --plan-from output/compare_before
    # then
    python benchmarks/compare_outputs.py compare output/compare_before output/compare_after

``--plan-from`` is optional while :data:`CHEAPER` is empty (every run is then at its defaults
anyway), but it is the safe way. The old tree need not have this script: run it from the new
tree with the old one as the working directory (or ``--repo``), e.g. from a worktree of the
commit before the change::

    cd ../baseline && PYTHONPATH=$PWD python ../main/benchmarks/compare_outputs.py record /tmp/before

and check the ``continuum:``/``cases:`` paths it prints (an editable install of another tree
must not win; PYTHONPATH or the working directory on sys.path decide).

``record OUT_DIR`` options: ``--repo DIR`` (the checkout to run, default the current
directory; it is the working directory of every subprocess, so with PYTHONPATH unset its own
``cases``/``continuum`` are imported from there), ``--plan-from DIR`` (run exactly the runs and
flags of an earlier record), ``--only NAME ...``, ``--defaults`` (every scene at its default
settings, without the cheaper flags below), ``--timeout S``, ``--keep-all`` (keep the PNG/VTK
files too), ``--force``. The manifest also records where ``continuum``/``cases`` were
imported from, the git commit of the checkout and the interpreter: check them.

Every scene runs at its default settings, except the ones in :data:`CHEAPER` (a scene whose
default run takes more than about 120 s on this project's 2-core machine), which run with the
documented cheaper flags there; the manifest records the flags, and ``--plan-from`` makes the
after-run use the same ones (``compare`` refuses runs whose commands differ).

``compare BEFORE_DIR AFTER_DIR`` prints per file "identical (bit for bit)" when the sha256s
match; otherwise, for a CSV, the largest relative difference |a - b| / max(|a|, tiny) of every
column that differs (a = BEFORE; also the largest absolute difference), and for a checkpoint
the same per array. Comment lines (``# ...``: the package version, the case parameters) are
compared apart from the data rows: a difference there is reported, never a failure. Columns
that are wall times (names with wall/elapsed/cpu_time/runtime) would be left out (no CSV has
one today; params.json carries the wall times and is only reported on, never a failure,
with its timing and version keys left out). The exit status is 1 when a data value differs
by more than ``--rtol`` (1e-12 by default; ``--atol`` to also accept small absolute
differences, default 0), a file or a run is missing, a header or the number of rows changed, a
run failed, or the two records ran different commands; 0 otherwise.

``default-rows RECORD_DIR OUT_JSON`` writes the final row of ``statistics.csv`` (and of a
homogeneous scene's ``cooling.csv``) of the scenes whose default run took less than
``--max-wall`` s (5 by default) in that record, with the exact command-line flags, for a
test to assert against (tests/data/default_outputs.json).

Only the standard library is imported, in this process.
"""

from __future__ import annotations

import argparse
import csv
import datetime as _dt
import hashlib
import io
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time
import zipfile
from pathlib import Path

MANIFEST = "manifest.json"
FORMAT = "granular-cooling compare_outputs 1"


#: Scenes whose default run takes more than about 120 s, with the cheaper flags they run with
#: instead and why. Measured on 2026-12-24, before continuum/ was split into rooms (2 cores,
#: shared): every scene's default run took 3-30 s (hot_spot the longest; the FEniCSx scenes
#: round_cell and cylinder_3d 4 and 8 s), so none needs cheaper flags today and this is empty; a
#: scene that becomes slow goes here as ``"name": (["--cells", "32", "--t-end", "1"], "default:
#: 128^2 for 40 Haff times, 300 s")``.
CHEAPER: dict[str, tuple[list[str], str]] = {}

#: a column whose name says it is a wall time: left out of the comparison
WALL_TIME_COLUMN = re.compile(r"wall|elapsed|cpu_time|runtime|per_s$", re.I)
#: params.json keys left out of its (informational) comparison: timing and provenance
VOLATILE_KEY = re.compile(r"wall|elapsed|created|versions|git|_per_s$|^command$|^time_s$|timing|profiler|"
                          r"duration|_start$", re.I)
#: checkpoint arrays that identify the run rather than hold data (reported, never a failure)
NPZ_NOTE_ONLY = {"fingerprint"}
#: the denominator's floor of the relative difference
TINY = sys.float_info.min
KEPT_SUFFIXES = (".csv", ".npz", ".json")


# ------------------------------------------------------------------------------------------
# small helpers
# ------------------------------------------------------------------------------------------
def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def split_csv(text: str):
    """(comment lines, header, rows) of a CSV as continuum.output.write_csv writes it: comment
    lines start with '#' (wherever they are), then a header line and the data rows."""
    comments, data = [], []
    for line in text.splitlines():
        if line.lstrip().startswith("#"):
            comments.append(line)
        elif line.strip():
            data.append(line)
    rows = list(csv.reader(io.StringIO("\n".join(data))))
    header, rows = (rows[0], rows[1:]) if rows else ([], [])
    return comments, header, rows


def csv_entry(path: Path) -> dict:
    text = path.read_text(encoding="utf-8")
    comments, header, rows = split_csv(text)
    data = "\n".join(line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#"))
    return {"type": "csv", "sha256": sha256(path), "size": path.stat().st_size,
            "data_sha256": hashlib.sha256(data.encode()).hexdigest(), "comments": comments,
            "header": header, "n_rows": len(rows),
            "wall_time_columns": [c for c in header if WALL_TIME_COLUMN.search(c)]}


def load_npz(path: Path) -> dict:
    """The arrays of an .npz as nested lists with dtype and shape, without numpy (the .npy
    format is simple): {name: (dtype str, shape, flat list of values)}."""
    import ast
    import struct

    out = {}
    with zipfile.ZipFile(path) as z:
        for name in z.namelist():
            raw = z.read(name)
            if raw[:6] != b"\x93NUMPY":
                raise ValueError(f"{path}:{name} is not an .npy array")
            major = raw[6]
            hlen_size = 2 if major == 1 else 4
            hlen = int.from_bytes(raw[8:8 + hlen_size], "little")
            head = ast.literal_eval(raw[8 + hlen_size:8 + hlen_size + hlen].decode("latin1"))
            body = raw[8 + hlen_size + hlen:]
            descr, shape = head["descr"], tuple(head["shape"])
            n = 1
            for s in shape:
                n *= s
            order = ">" if descr[0] == ">" else "<"
            kind, size = descr[1], int(descr[2:])
            if kind == "f":
                fmt = {8: "d", 4: "f"}[size]
                vals = list(struct.unpack(f"{order}{n}{fmt}", body[:n * size]))
            elif kind in "iu":
                fmt = {8: "q", 4: "i", 2: "h", 1: "b"}[size]
                fmt = fmt.upper() if kind == "u" else fmt
                vals = list(struct.unpack(f"{order}{n}{fmt}", body[:n * size]))
            elif kind == "b":
                vals = [bool(b) for b in body[:n]]
            elif kind == "U":
                enc = "utf-32-le" if order == "<" else "utf-32-be"
                vals = [body[i * 4 * size:(i + 1) * 4 * size].decode(enc).rstrip("\x00") for i in range(n)]
            else:
                vals = [body.hex()]  # anything else: its bytes
            out[name[:-4] if name.endswith(".npy") else name] = (descr, shape, vals)
    return out


def npz_entry(path: Path) -> dict:
    arrays = load_npz(path)
    return {"type": "npz", "sha256": sha256(path), "size": path.stat().st_size,
            "arrays": {k: {"dtype": d, "shape": list(s),
                           "sha256": hashlib.sha256(repr(v).encode()).hexdigest()}
                       for k, (d, s, v) in arrays.items()}}


def file_entry(path: Path) -> dict:
    if path.suffix == ".csv":
        return csv_entry(path)
    if path.suffix == ".npz":
        try:
            return npz_entry(path)
        except Exception as exc:  # noqa: BLE001 - an unreadable checkpoint is reported, not fatal
            return {"type": "npz", "sha256": sha256(path), "size": path.stat().st_size, "error": str(exc)}
    kind = "json" if path.suffix == ".json" else "other"
    return {"type": kind, "sha256": sha256(path), "size": path.stat().st_size}


def run_cmd(argv, cwd, env, timeout=None):
    start = time.perf_counter()
    try:
        p = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout,
                           stdin=subprocess.DEVNULL)
        rc, out, err = p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired as exc:
        rc = "timeout"
        out = exc.stdout.decode() if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        err = (exc.stderr.decode() if isinstance(exc.stderr, bytes) else (exc.stderr or "")) + \
            f"\n[compare_outputs] killed after {timeout} s\n"
    return rc, out, err, time.perf_counter() - start


def provenance(repo: Path, env) -> dict:
    probe = ("import json, sys, importlib\n"
             "out = {'executable': sys.executable, 'python': sys.version.split()[0]}\n"
             "for m in ('continuum', 'cases', 'closures'):\n"
             "    try:\n"
             "        out[m] = importlib.import_module(m).__file__\n"
             "    except Exception as exc:\n"
             "        out[m] = 'import failed: %r' % exc\n"
             "print(json.dumps(out))\n")
    rc, out, err, _ = run_cmd([sys.executable, "-c", probe], repo, env, 120)
    info = json.loads(out) if rc == 0 else {"probe_failed": err.strip()}
    for key, argv in (("git_commit", ["git", "-C", str(repo), "rev-parse", "HEAD"]),
                      ("git_status", ["git", "-C", str(repo), "status", "--porcelain", "--untracked-files=no"])):
        rc, out, _, _ = run_cmd(argv, repo, env, 30)
        info[key] = out.strip() if rc == 0 else None
    info["env"] = {k: env[k] for k in sorted(env) if k in ("PYTHONPATH", "OMP_NUM_THREADS", "OMP_WAIT_POLICY",
                   "NUMBA_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS", "NUMBA_CACHE_DIR",
                   "GRANULAR_COOLING_CACHE", "VIRTUAL_ENV")}
    return info


# ------------------------------------------------------------------------------------------
# record
# ------------------------------------------------------------------------------------------
def list_scenes(repo: Path, env) -> list[str]:
    rc, out, err, _ = run_cmd([sys.executable, "-m", "cases.cli", "list"], repo, env, 300)
    if rc != 0:
        sys.exit(f"error: 'python -m cases.cli list' failed in {repo}:\n{err}")
    return [line.split()[0] for line in out.splitlines() if line.strip() and not line[0].isspace()]


def figure_cases(repo: Path, env) -> list[str]:
    """The figure cases (``python -m cases.<name>``) of the recorded tree: its cases.CASES."""
    rc, out, err, _ = run_cmd([sys.executable, "-c", "import cases; print(' '.join(cases.CASES))"], repo, env, 300)
    if rc != 0:
        sys.exit(f"error: reading cases.CASES failed in {repo}:\n{err}")
    return out.split()


def plan_runs(args, repo, env) -> list[dict]:
    """The runs: name, kind, module, flags (besides --output and, for scenes, --no-progress)."""
    if args.plan_from:
        before = load_manifest(Path(args.plan_from))
        runs = [{k: r[k] for k in ("name", "kind", "module", "flags", "reason")} for r in before["runs"]]
        scenes_now = list_scenes(repo, env)
        known = {r["name"] for r in runs}
        for s in scenes_now:
            if f"scene:{s}" not in known:
                print(f"note: scene {s} is not in {args.plan_from}: run at its defaults")
                runs.append({"name": f"scene:{s}", "kind": "scene", "module": "cases.cli", "flags": [],
                             "reason": "not in the plan it follows: defaults"})
    else:
        runs = []
        for s in list_scenes(repo, env):
            flags, reason = ([], "default settings") if args.defaults or s not in CHEAPER else CHEAPER[s]
            runs.append({"name": f"scene:{s}", "kind": "scene", "module": "cases.cli", "flags": list(flags),
                         "reason": reason})
        for f in figure_cases(repo, env):
            runs.append({"name": f"fig:{f}", "kind": "figure", "module": f"cases.{f}", "flags": [],
                         "reason": "default settings"})
    if args.only:
        wanted = set(args.only)
        runs = [r for r in runs if r["name"] in wanted or r["name"].split(":", 1)[1] in wanted]
    return runs


def command(run: dict, out_dir: str, force: bool) -> list[str]:
    """The command line after the interpreter."""
    if run["kind"] == "scene":
        argv = ["-m", "cases.cli", "run", run["name"].split(":", 1)[1], "--output", out_dir, "--no-progress"]
    else:
        argv = ["-m", run["module"], "--output", out_dir]
    return argv + (["--force"] if force else []) + list(run["flags"])


def record(args) -> int:
    repo = Path(args.repo).resolve()
    out = Path(args.out_dir).resolve()
    if out.exists() and any(out.iterdir()) and not args.force:
        sys.exit(f"error: {out} is not empty (--force to replace its runs)")
    out.mkdir(parents=True, exist_ok=True)
    env = os.environ.copy()
    env.setdefault("OMP_WAIT_POLICY", "passive")
    prov = provenance(repo, env)
    print(f"recording {repo} into {out}")
    for key in ("executable", "continuum", "cases", "closures", "git_commit"):
        print(f"  {key}: {prov.get(key)}")
    if prov.get("git_status"):
        print("  note: the checkout has uncommitted changes (git status --porcelain in the manifest)")
    runs = plan_runs(args, repo, env)
    manifest = {"format": FORMAT, "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
                "repo": str(repo), "provenance": prov, "runs": []}
    (out / "logs").mkdir(exist_ok=True)
    failed = 0
    for run in runs:
        slug = run["name"].replace(":", "_")
        run_dir = out / "runs" / slug
        if run_dir.exists():
            shutil.rmtree(run_dir)  # a folder of this record's own (--force)
        argv = command(run, str(run_dir), False)
        print(f"{run['name']} {' '.join(run['flags']) or '(defaults)'}", end=" ... ", flush=True)
        rc, so, se, wall = run_cmd([sys.executable] + argv, repo, env, args.timeout)
        (out / "logs" / f"{slug}.log").write_text(f"$ {sys.executable} {' '.join(argv)}\n"
                                                  f"[exit {rc}, {wall:.2f} s]\n--- stdout\n{so}\n--- stderr\n{se}")
        files = {}
        if run_dir.exists():
            for p in sorted(run_dir.rglob("*")):
                if p.is_file() and not p.name.startswith("."):
                    rel = p.relative_to(run_dir).as_posix()
                    files[rel] = file_entry(p)
                    if not args.keep_all and p.suffix not in KEPT_SUFFIXES:
                        files[rel]["kept"] = False
                        p.unlink()
        n_csv = sum(1 for f in files.values() if f["type"] == "csv")
        print(f"{wall:.1f} s, exit {rc}, {n_csv} CSV")
        if rc != 0:
            failed += 1
            print(f"  FAILED: see {out / 'logs' / (slug + '.log')}: " + (se.strip().splitlines() or ["?"])[-1])
        manifest["runs"].append(run | {"argv": argv, "output_dir": str(run_dir), "wall_s": round(wall, 3),
                                       "returncode": rc, "log": f"logs/{slug}.log", "files": files})
        (out / MANIFEST).write_text(json.dumps(manifest, indent=1) + "\n")  # after every run
    total = sum(r["wall_s"] for r in manifest["runs"])
    print(f"wrote {out / MANIFEST}: {len(runs)} runs in {total:.0f} s" + (f", {failed} FAILED" if failed else ""))
    return 1 if failed else 0


def load_manifest(d: Path) -> dict:
    path = d / MANIFEST if d.is_dir() else d
    if not path.exists():
        sys.exit(f"error: no {MANIFEST} in {d}")
    m = json.loads(path.read_text())
    if m.get("format") != FORMAT:
        sys.exit(f"error: {path} is not a manifest of this script ({m.get('format')!r})")
    m["_dir"] = path.parent
    return m


# ------------------------------------------------------------------------------------------
# compare
# ------------------------------------------------------------------------------------------
def _num(s: str):
    try:
        return float(s)
    except ValueError:
        return None


def value_diff(a, b):
    """(relative, absolute) difference of two values (a: BEFORE); NaN == NaN, inf == inf."""
    if a == b:
        return 0.0, 0.0
    if isinstance(a, str) or isinstance(b, str) or a is None or b is None:
        return math.inf, math.inf
    if math.isnan(a) and math.isnan(b):
        return 0.0, 0.0
    if math.isnan(a) or math.isnan(b) or math.isinf(a) or math.isinf(b):
        return math.inf, math.inf
    d = abs(a - b)
    return d / max(abs(a), TINY), d


def _fmt(x: float) -> str:
    return "0" if x == 0 else ("inf" if math.isinf(x) else f"{x:.3g}")


class Report:
    def __init__(self, rtol, atol):
        self.rtol, self.atol = rtol, atol
        self.failures, self.notes = [], []
        self.counts = {"identical": 0, "within": 0, "differ": 0, "missing": 0}

    def fail(self, where, msg):
        self.failures.append(f"{where}: {msg}")
        print(f"    FAIL: {msg}")

    def note(self, where, msg):
        self.notes.append(f"{where}: {msg}")
        print(f"    note: {msg}")

    def exceeds(self, rel, ab):
        return rel > self.rtol and ab > self.atol


def compare_columns(rep, where, names, before_cols, after_cols, skip=()):
    """Per column the largest relative (and absolute) difference; returns True when all are within."""
    worst_ok, lines = True, []
    identical = 0
    for j, name in enumerate(names):
        if name in skip:
            continue
        rel_max, abs_max, at = 0.0, 0.0, None
        for i, (a, b) in enumerate(zip(before_cols[j], after_cols[j])):
            if a == b:
                continue
            na, nb = _num(a), _num(b)
            rel, ab = (math.inf, math.inf) if na is None or nb is None else value_diff(na, nb)  # text changed: inf
            if rel > rel_max or (rel == rel_max and ab > abs_max):
                rel_max, abs_max, at = rel, ab, (i, a, b)
        if at is None:
            identical += 1
            continue
        bad = rep.exceeds(rel_max, abs_max)
        worst_ok &= not bad
        lines.append(f"      {name}: rel {_fmt(rel_max)}, abs {_fmt(abs_max)} (row {at[0]}: {at[1]} -> {at[2]})"
                     + ("  > tolerance" if bad else ""))
    for line in lines:
        print(line)
    if lines and identical:
        print(f"      ({identical} other columns identical)")
    return worst_ok


def compare_csv(rep, where, fb: Path, fa: Path, eb: dict, ea: dict):
    cb, hb, rb = split_csv(fb.read_text(encoding="utf-8"))
    ca, ha, ra = split_csv(fa.read_text(encoding="utf-8"))
    comment_note = None
    if cb != ca:
        changed = [f"{x!r} -> {y!r}" for x, y in zip(cb, ca) if x != y]
        if len(cb) != len(ca):
            changed.append(f"{len(cb)} -> {len(ca)} comment lines")
        comment_note = "comment lines differ (not a failure): " + "; ".join(changed[:4]) + \
            (f" (+{len(changed) - 4} more)" if len(changed) > 4 else "")
    if hb != ha:
        print(f"  {where}: header differs")
        rep.counts["differ"] += 1
        rep.fail(where, f"header changed: {hb} -> {ha}")
        return
    if len(rb) != len(ra):
        print(f"  {where}: {len(rb)} rows -> {len(ra)} rows")
        rep.counts["differ"] += 1
        rep.fail(where, f"number of rows changed: {len(rb)} -> {len(ra)}")
        return
    skip = [c for c in hb if WALL_TIME_COLUMN.search(c)]
    if rb == ra:
        print(f"  {where}: data rows identical (bit for bit)"
              + (f"; wall-time columns {skip} included" if skip else ""))
        rep.counts["identical"] += 1
    else:
        cols_b = [list(c) for c in zip(*rb)] if rb else [[] for _ in hb]
        cols_a = [list(c) for c in zip(*ra)] if ra else [[] for _ in ha]
        print(f"  {where}: data differ, {len(rb)} rows; largest difference per column"
              + (f" (wall-time columns left out: {', '.join(skip)})" if skip else "") + ":")
        ok = compare_columns(rep, where, hb, cols_b, cols_a, skip=skip)
        if ok:
            rep.counts["within"] += 1
            print(f"    within rtol {rep.rtol:g}" + (f" / atol {rep.atol:g}" if rep.atol else ""))
        else:
            rep.counts["differ"] += 1
            rep.fail(where, f"differs beyond rtol {rep.rtol:g}" + (f" / atol {rep.atol:g}" if rep.atol else ""))
    if comment_note:
        rep.note(where, comment_note)


def compare_npz(rep, where, fb: Path, fa: Path):
    try:
        ab, aa = load_npz(fb), load_npz(fa)
    except Exception as exc:  # noqa: BLE001
        rep.counts["differ"] += 1
        print(f"  {where}: cannot be read")
        rep.fail(where, f"cannot read the checkpoints: {exc}")
        return
    if set(ab) != set(aa):
        rep.counts["differ"] += 1
        print(f"  {where}: arrays differ")
        rep.fail(where, f"arrays {sorted(ab)} -> {sorted(aa)}")
        return
    notes, bad, diff_lines = [], False, []
    for k in sorted(ab):
        (db, sb, vb), (da, sa, va) = ab[k], aa[k]
        if vb == va and sb == sa:
            continue
        if k in NPZ_NOTE_ONLY:
            notes.append(f"{k} {vb[:1]} -> {va[:1]}")
            continue
        if sb != sa:
            bad = True
            diff_lines.append(f"      {k}: shape {sb} -> {sa}")
            continue
        rel_max, abs_max = 0.0, 0.0
        for x, y in zip(vb, va):
            if x != y:
                r, a = value_diff(x, y)
                rel_max, abs_max = max(rel_max, r), max(abs_max, a)
        over = rep.exceeds(rel_max, abs_max)
        bad |= over
        diff_lines.append(f"      {k} {list(sb)}: rel {_fmt(rel_max)}, abs {_fmt(abs_max)}"
                          + ("  > tolerance" if over else ""))
    if not diff_lines:
        print(f"  {where}: arrays identical (bit for bit)")
        rep.counts["identical"] += 1
    else:
        print(f"  {where}: arrays differ; largest difference per array:")
        for line in diff_lines:
            print(line)
        if bad:
            rep.counts["differ"] += 1
            rep.fail(where, f"differs beyond rtol {rep.rtol:g}")
        else:
            rep.counts["within"] += 1
            print(f"    within rtol {rep.rtol:g}")
    if notes:
        rep.note(where, "identifying arrays differ (not a failure; --resume of an old checkpoint "
                        "would refuse it): " + "; ".join(notes))


def _flatten(obj, prefix=""):
    if isinstance(obj, dict):
        for k, v in obj.items():
            if VOLATILE_KEY.search(str(k)):
                continue
            yield from _flatten(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _flatten(v, f"{prefix}[{i}]")
    else:
        yield prefix, obj


def compare_json(rep, where, fb: Path, fa: Path, dir_b: str, dir_a: str):
    """params.json: reported on, never a failure (timing and version keys left out)."""
    def load(p, d):
        text = p.read_text(encoding="utf-8").replace(d, "{OUT}")
        return dict(_flatten(json.loads(text)))
    try:
        jb, ja = load(fb, dir_b), load(fa, dir_a)
    except Exception as exc:  # noqa: BLE001
        print(f"  {where}: not comparable ({exc})")
        return
    diffs = [f"{k}: {jb.get(k, '<absent>')!r} -> {ja.get(k, '<absent>')!r}"
             for k in sorted(set(jb) | set(ja)) if jb.get(k, "<absent>") != ja.get(k, "<absent>")]
    if not diffs:
        print(f"  {where}: same (timing/version keys left out)")
    else:
        print(f"  {where}: {len(diffs)} values differ outside timing/version keys (not a failure):")
        for d in diffs[:8]:
            print(f"      {d[:200]}")
        if len(diffs) > 8:
            print(f"      ... {len(diffs) - 8} more")
        rep.notes.append(f"{where}: {len(diffs)} params.json values differ")


def compare(args) -> int:
    before, after = load_manifest(Path(args.before)), load_manifest(Path(args.after))
    rep = Report(args.rtol, args.atol)
    for label, m in (("BEFORE", before), ("AFTER", after)):
        p = m["provenance"]
        print(f"{label}: {m['_dir']} (repo {m['repo']}, commit {p.get('git_commit')}"
              + (", uncommitted changes" if p.get("git_status") else "") + f"; continuum from {p.get('continuum')})")
    runs_b = {r["name"]: r for r in before["runs"]}
    runs_a = {r["name"]: r for r in after["runs"]}
    for name in list(runs_b) + [n for n in runs_a if n not in runs_b]:
        rb, ra = runs_b.get(name), runs_a.get(name)
        print(f"{name}" + (f"  [flags: {' '.join(rb['flags']) or 'defaults'}]" if rb else ""))
        if rb is None:
            rep.fail(name, "only in AFTER")
            continue
        if ra is None:
            rep.counts["missing"] += len([f for f in rb["files"].values() if f["type"] in ("csv", "npz")])
            rep.fail(name, "run missing in AFTER")
            continue
        print(f"  wall time {rb['wall_s']:.1f} s -> {ra['wall_s']:.1f} s")
        if rb["flags"] != ra["flags"] or rb["kind"] != ra["kind"]:
            rep.fail(name, f"not the same command: flags {rb['flags']} -> {ra['flags']} (record AFTER with "
                           f"--plan-from BEFORE)")
            continue
        for label, r in (("BEFORE", rb), ("AFTER", ra)):
            if r["returncode"] != 0:
                rep.fail(name, f"the run failed in {label} (exit {r['returncode']}, see {r['log']})")
        dir_b = Path(before["_dir"]) / "runs" / name.replace(":", "_")
        dir_a = Path(after["_dir"]) / "runs" / name.replace(":", "_")
        checked = lambda f: f["type"] in ("csv", "npz")  # noqa: E731
        for fname in sorted(set(rb["files"]) | set(ra["files"])):
            eb, ea = rb["files"].get(fname), ra["files"].get(fname)
            where = f"{name}/{fname}"
            if eb is None or ea is None:
                if (eb or ea)["type"] in ("csv", "npz"):
                    print(f"  {fname}: only in {'AFTER' if eb is None else 'BEFORE'}")
                    if eb is not None:
                        rep.counts["missing"] += 1
                    rep.fail(where, f"only in {'AFTER' if eb is None else 'BEFORE'}")
                else:
                    rep.note(where, f"only in {'AFTER' if eb is None else 'BEFORE'}")
                continue
            if not checked(eb):
                if eb["type"] == "json" and (dir_b / fname).exists() and (dir_a / fname).exists():
                    compare_json(rep, fname, dir_b / fname, dir_a / fname, rb["output_dir"], ra["output_dir"])
                continue
            fb, fa = dir_b / fname, dir_a / fname
            if not fb.exists() or not fa.exists():
                print(f"  {fname}: the copy in {'BEFORE' if not fb.exists() else 'AFTER'} is missing")
                rep.counts["missing"] += 1
                rep.fail(where, f"copy missing: {fb if not fb.exists() else fa}")
                continue
            sha_b, sha_a = sha256(fb), sha256(fa)
            if sha_b == sha_a:
                print(f"  {fname}: identical (bit for bit)")
                rep.counts["identical"] += 1
            elif eb["type"] == "csv":
                compare_csv(rep, fname, fb, fa, eb, ea)
            else:
                compare_npz(rep, fname, fb, fa)
            for label, e, actual in (("BEFORE", eb, sha_b), ("AFTER", ea, sha_a)):
                if actual != e["sha256"]:
                    rep.note(where, f"the copy in {label} was changed after it was recorded (its sha256 is not "
                                    "the manifest's): the copy was compared")
        others_b = {k: v["sha256"] for k, v in rb["files"].items() if v["type"] == "other"}
        others_a = {k: v["sha256"] for k, v in ra["files"].items() if v["type"] == "other"}
        if others_b:
            same = sum(1 for k, v in others_b.items() if others_a.get(k) == v)
            print(f"  other files (PNG, VTK; not checked): {same} of {len(others_b)} identical bit for bit")
    c = rep.counts
    print(f"\nsummary: {c['identical']} files identical (bit for bit), {c['within']} within rtol {rep.rtol:g}, "
          f"{c['differ']} differ beyond it, {c['missing']} missing; {len(rep.notes)} notes")
    if rep.failures:
        print(f"{len(rep.failures)} FAILURES:")
        for f in rep.failures:
            print(f"  {f}")
        return 1
    print("OK: no data differ beyond the tolerance")
    return 0


# ------------------------------------------------------------------------------------------
# default-rows
# ------------------------------------------------------------------------------------------
def default_rows(args) -> int:
    m = load_manifest(Path(args.record))
    prov = m["provenance"]
    doc = {
        "description": "Final row of statistics.csv (cooling.csv for a homogeneous scene) of the scenes whose "
                       f"default command-line run took under {args.max_wall:g} s, written by the code of commit "
                       f"{prov.get('git_commit')}: a refactored tree must reproduce them to round-off. Run "
                       "'python <argv...>' with --output replaced by a fresh folder, from the repository root.",
        "produced_by": f"python benchmarks/compare_outputs.py default-rows {args.record} {args.out_json} "
                       f"--max-wall {args.max_wall:g}",
        "git_commit": prov.get("git_commit"),
        "python": prov.get("python"),
        "scenes": {},
    }
    for r in m["runs"]:
        if r["kind"] != "scene" or r["flags"] or r["returncode"] != 0 or r["wall_s"] >= args.max_wall:
            continue
        scene = r["name"].split(":", 1)[1]
        fname = "statistics.csv" if "statistics.csv" in r["files"] else "cooling.csv"
        path = Path(m["_dir"]) / "runs" / r["name"].replace(":", "_") / fname
        comments, header, rows = split_csv(path.read_text(encoding="utf-8"))
        last = rows[-1]
        argv = list(r["argv"])
        argv[argv.index("--output") + 1] = "OUTPUT_DIR"
        doc["scenes"][scene] = {
            "argv": argv, "flags": r["flags"], "file": fname, "wall_s": r["wall_s"], "n_rows": len(rows),
            "final_row": {h: float(v) for h, v in zip(header, last)},
            "final_row_csv": ",".join(last),
        }
        print(f"{scene}: {fname}, {len(rows)} rows, {r['wall_s']:.1f} s")
    Path(args.out_json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out_json).write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {args.out_json}: {len(doc['scenes'])} scenes")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python benchmarks/compare_outputs.py",
                                 description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="mode", required=True)
    r = sub.add_parser("record", help="run every scene and figure case through the command line")
    r.add_argument("out_dir")
    r.add_argument("--repo", default=".", help="the checkout to run: the cwd of every subprocess (default: .)")
    r.add_argument("--plan-from", metavar="DIR", help="run exactly the runs and flags of this earlier record")
    r.add_argument("--only", nargs="+", metavar="NAME", help="only these scenes / figure cases")
    r.add_argument("--defaults", action="store_true", help="every scene at its defaults (ignore CHEAPER)")
    r.add_argument("--timeout", type=float, default=3600.0, help="seconds per run before it is killed (3600)")
    r.add_argument("--keep-all", action="store_true", help="keep the PNG and VTK files too")
    r.add_argument("--force", action="store_true", help="record into a non-empty folder (its runs are replaced)")
    c = sub.add_parser("compare", help="compare two records")
    c.add_argument("before")
    c.add_argument("after")
    c.add_argument("--rtol", type=float, default=1e-12, help="relative tolerance (default 1e-12)")
    c.add_argument("--atol", type=float, default=0.0, help="absolute differences accepted too (default 0)")
    d = sub.add_parser("default-rows", help="final rows of the fast default scenes, for a test")
    d.add_argument("record")
    d.add_argument("out_json")
    d.add_argument("--max-wall", type=float, default=5.0, help="largest wall time of a scene taken [s] (5)")
    args = ap.parse_args(argv)
    return {"record": record, "compare": compare, "default-rows": default_rows}[args.mode](args)


if __name__ == "__main__":
    sys.exit(main())
