"""The snapshot of a folder tree the command-line tables compare before and after a bad input."""

import os
import stat
from pathlib import Path


def tree(root):
    """Every path under ``root`` with whether it is a folder, its size and modification time."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            st = p.lstat()
            out[str(p.relative_to(root))] = (stat.S_ISDIR(st.st_mode), st.st_size, st.st_mtime_ns)
    return out
