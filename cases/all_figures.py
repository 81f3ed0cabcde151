"""Run every figure case into ``output/figures/<case name>/`` (``python -m cases.all_figures``).

``--output DIR`` changes the parent folder, ``--force`` allows a non-empty one (and is
passed on to every case). Each case runs with its default parameters; run a case module
on its own to change them. A ``summary.json`` with the wall time of every case is
written next to the case folders.
"""

from __future__ import annotations

import argparse
import importlib
import time
from pathlib import Path

from cases import CASES
from cases._common import cli, versions
from continuum.io.files import prepare_output_dir, write_json


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(prog="python -m cases.all_figures",
                                     description=__doc__.strip().split("\n\n")[0])
    parser.add_argument("--output", type=Path, default=Path("output") / "figures",
                        help="parent output directory (default: output/figures)")
    parser.add_argument("--force", action="store_true",
                        help="write into an existing non-empty output directory")
    parser.add_argument("--only", nargs="+", choices=CASES, default=list(CASES),
                        help="run only these cases")
    args = parser.parse_args(argv)
    top = prepare_output_dir(args.output, force=args.force)
    runs, timings = {}, {}
    t0 = time.perf_counter()
    for name in args.only:
        module = importlib.import_module(f"cases.{name}")
        case_argv = ["--output", str(top / name)] + (["--force"] if args.force else [])
        start = time.perf_counter()
        runs[name] = module.main(case_argv)
        timings[name] = round(time.perf_counter() - start, 3)
    total = time.perf_counter() - t0
    summary = {"cases": {n: {"output_dir": str(r.output_dir), "wall_time_s": timings[n],
                             "files": [p.name for p in r.files]} for n, r in runs.items()},
               "total_wall_time_s": round(total, 3), "versions": versions()}
    path = write_json(top / "summary.json", summary)
    print(f"wrote {path}")
    print(f"all_figures: {len(runs)} cases in {top} ({total:.2f} s)")
    return runs


if __name__ == "__main__":
    cli(main)
