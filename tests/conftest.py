import os
import sys

# Tests run from a clean clone; make the repo importable without relying on an install.
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
