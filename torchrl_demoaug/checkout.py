"""Where this checkout keeps what lives beside the package: Hydra's config (``conf/``) and the scripts.

Code that composes a config or starts a script finds them here, so that the package, the config
and the scripts it starts are one checkout's.
"""

from __future__ import annotations

from pathlib import Path

REPO_DIR = Path(__file__).resolve().parents[1]
CONF_DIR = REPO_DIR / "conf"
SCRIPTS_DIR = REPO_DIR / "scripts"
