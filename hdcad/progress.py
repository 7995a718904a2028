"""Progress bars for long work (sweeps, checks over many positions): tqdm when enabled."""


def progress(items, enabled: bool, desc: str, unit: str = "it", total: int | None = None):
    """``items`` wrapped in a tqdm bar (on stderr) when ``enabled`` and tqdm is installed."""
    if not enabled:
        return items
    try:
        from tqdm import tqdm
    except ImportError:  # pragma: no cover
        return items
    return tqdm(items, desc=desc, unit=unit, total=total, leave=False)
