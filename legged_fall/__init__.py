"""legged_fall: learning arm-assisted fall damage reduction and recovery for legged mobile manipulators."""

from pathlib import Path

ROOT_DIR = Path(__file__).resolve().parent.parent
LOGS_DIR = ROOT_DIR / "logs"
