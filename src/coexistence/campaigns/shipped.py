"""Where the shipped campaign files live, and how a campaign name or path is resolved.

The campaign files ship as package data (``coexistence/data/campaigns``, found with
:func:`coexistence.data.data_dir`; the top-level ``campaigns`` of a checkout links to it); the
base scenarios written for campaigns are in its ``bases/`` folder. This module is the one
place that knows the folder.
"""

from __future__ import annotations

from pathlib import Path

from coexistence.data import data_dir
from coexistence.errors import UnknownChoiceError

#: Folder of the campaign files shipped with the project.
CAMPAIGN_DIR = data_dir("campaigns")


def shipped_campaigns() -> list[Path]:
    """The campaign files shipped in ``campaigns/``, sorted by name."""
    return sorted(CAMPAIGN_DIR.glob("*.toml"))


def resolve_campaign_path(name_or_path: str | Path) -> Path:
    """A path as given if it exists, else the shipped campaign of that name (with or without
    ``.toml``); :class:`UnknownChoiceError` listing the shipped names otherwise."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    candidate = CAMPAIGN_DIR / (p.name if p.suffix == ".toml" else f"{p.name}.toml")
    if candidate.is_file():
        return candidate
    raise UnknownChoiceError("campaign", str(name_or_path), [c.stem for c in shipped_campaigns()])
