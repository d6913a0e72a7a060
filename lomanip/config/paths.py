"""Where the package's data lives: scenarios in diagrams/, model files in models/."""

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent.parent
DIAGRAMS_DIR = REPO_ROOT / "diagrams"
MODELS_DIR = REPO_ROOT / "models"
