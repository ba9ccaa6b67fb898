# SPDX-License-Identifier: Apache-2.0
"""Where the project's files and built binaries are (set by host_tools/vsa, or found from here)."""
import os
from pathlib import Path

ROOT = Path(os.environ.get("VSA_ROOT", Path(__file__).resolve().parents[2]))
BUILD = Path(os.environ.get("VSA_BUILD", ROOT / "build" / "host-release"))
DEFAULT_CONFIG = ROOT / "config" / "default_actuator.yaml"
TABLE_GEN = "host_tools/table_gen/vsa_table_gen"  # the spring table generator (binary(TABLE_GEN))


def binary(relpath: str) -> Path:
    """A built program, e.g. binary('host_tools/model_cli/vsa_model'); a clear error if not built."""
    path = BUILD / relpath
    if not path.exists():
        raise FileNotFoundError(f"{path} is not built: run host_tools/vsa build")
    return path
