"""Design templates: the TOML files in the repository's ``templates/`` folder."""

from __future__ import annotations

import os
from pathlib import Path

from .errors import DesignError


def templates_dir() -> Path:
    """``$HDCAD_TEMPLATES``, else the ``templates/`` folder beside the package."""
    env = os.environ.get("HDCAD_TEMPLATES")
    return Path(env) if env else Path(__file__).resolve().parents[1] / "templates"


def _summary(path: Path) -> str:
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.startswith("#"):
            return line.lstrip("# ").strip()
    return ""


def list_templates() -> list[tuple[str, str]]:
    folder = templates_dir()
    return [(p.stem, _summary(p)) for p in sorted(folder.glob("*.toml"))]


def template_path(name: str) -> Path:
    path = templates_dir() / f"{name}.toml"
    if not path.is_file():
        names = ", ".join(n for n, _ in list_templates())
        raise DesignError("", f"no template named {name!r}; known: {names}")
    return path


def load_template(name: str):
    """The design of a template (a :class:`hdcad.Design`); errors name the template or key."""
    from .design import load_design
    return load_design(template_path(name))
