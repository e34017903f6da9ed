"""Suite-wide set-up: no test reads or writes the user's ~/.cache (the KB snapshot cache)."""

from __future__ import annotations

import os
import tempfile

_CACHE = tempfile.mkdtemp(prefix="symbolink-test-cache-")
os.environ["SYMBOLINK_CACHE_DIR"] = _CACHE
