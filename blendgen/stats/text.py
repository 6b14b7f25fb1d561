"""Readable values for the report and its warnings: numbers with sensible digits, ranges, frame lists,
lighting settings; "–" where there is no value."""

from __future__ import annotations

import numpy as np

from blendgen.conventions import linear_to_srgb

NONE = "–"
# recipe scene settings (docs/recipe.md, "Scenes"): label and unit
SETTINGS = {"time_of_day": ("time of day", " h"), "sun_elevation": ("sun elevation", "°"),
            "sun_azimuth": ("sun azimuth", "°"), "sun_strength": ("sun strength", ""),
            "sky_strength": ("sky strength", ""), "light_strength": ("light strength", "")}


def number(value, digits: int = 3) -> str:
    """``digits`` significant digits, no exponent for everyday magnitudes, thousands separated."""
    if value is None:
        return NONE
    if isinstance(value, int) or float(value).is_integer() and abs(value) < 1e15:
        return f"{int(value):,}"
    if abs(value) >= 10 ** digits:
        return f"{round(value):,}"
    text = f"{value:.{digits}g}"
    return text if "e" not in text else f"{value:.{digits}f}".rstrip("0").rstrip(".")


def share(value, digits: int = 3) -> str:
    """A fraction 0..1 as a percentage."""
    return NONE if value is None else f"{number(100 * value, digits)} %"


def span(pair, unit: str = "", digits: int = 3) -> str:
    """[low, high] as "low–high unit" (one value when equal)."""
    if not pair:
        return NONE
    low, high = (number(v, digits) for v in pair)
    return (low if low == high else f"{low}–{high}") + (f" {unit}" if unit else "")


def resolution(size: str) -> str:
    """"160x120" as "160×120"."""
    return size.replace("x", "×")


def outside(hist: dict, digits: int = 3) -> list[str]:
    """A histogram's values outside its fixed bins, per side: "n below edge", "m above edge"."""
    return [f"{number(hist[side])} {side} {number(hist['edges'][end], digits)}"
            for side, end in (("below", 0), ("above", -1)) if hist[side]]


def box(size) -> str:
    return NONE if not size else f"{size[0]}×{size[1]}"


def frames(numbers: list[int], limit: int = 8) -> str:
    """Frame numbers as runs: "1–3, 7, 9–12" (the first ``limit`` runs, then "…")."""
    runs: list[list[int]] = []
    for n in sorted(numbers):
        if runs and n == runs[-1][1] + 1:
            runs[-1][1] = n
        else:
            runs.append([n, n])
    text = [str(a) if a == b else f"{a}–{b}" for a, b in runs]
    return ", ".join(text[:limit]) + (", …" if len(text) > limit else "")


def words(key: str) -> str:
    return key.replace("_", " ")


def lighting(settings: dict) -> str:
    """Recipe sun/sky settings, e.g. "sun elevation 30°, sky strength 1"; None values left out."""
    parts = []
    order = list(SETTINGS)
    for key, value in sorted(settings.items(), key=lambda kv: (order.index(kv[0]) if kv[0] in order else len(order),
                                                               kv[0])):
        if value is None:
            continue
        label, unit = SETTINGS.get(key, (words(key), ""))
        parts.append(f"{label} {number(value) if isinstance(value, (int, float)) else value}{unit}")
    return ", ".join(parts) or NONE


def color(rgb) -> str | None:
    """A recipe colour (linear [r, g, b], 0..1) as CSS sRGB hex, or None."""
    if not isinstance(rgb, (list, tuple)) or len(rgb) != 3:
        return None
    srgb = linear_to_srgb(np.clip(np.asarray(rgb, dtype=np.float64), 0.0, 1.0))
    return "#" + "".join(f"{round(255 * c):02x}" for c in srgb)
