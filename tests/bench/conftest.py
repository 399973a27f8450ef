import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:
    sys.path.insert(0, HERE)
# worker processes (local pool with spawn, dask nannies, subprocess campaigns) import it too
os.environ["PYTHONPATH"] = HERE + os.pathsep + os.environ.get("PYTHONPATH", "")

import toyplanner  # noqa: E402,F401  registers "test-toy"
