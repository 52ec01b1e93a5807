"""What the tests share: the checkout's root, whether this is CI, and (in the modules
beside this one) subprocess runners, image comparisons, the formulas' references, the
browser driver and the window drivers."""

from __future__ import annotations

import os
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
IN_CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")
