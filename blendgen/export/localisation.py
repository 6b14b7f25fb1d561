"""Relative localisation table (``localisation/<seq>.csv``): every drone and bird in every frame, left
camera frame."""

from __future__ import annotations

import csv
import io

HEADER = ["frame", "time", "id", "name", "class", "x", "y", "z", "distance", "azimuth_deg", "elevation_deg",
          "vx", "vy", "vz", "relative_speed", "visible"]


def localisation_csv(labels: dict) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(HEADER)
    for o in labels["objects"]:
        numbers = [*o["position"], o["distance"], o["azimuth"], o["elevation"],
                   *o["velocity"], o["relative_speed"]]
        writer.writerow([o["frame"], f"{o['time']:.6f}", o["id"], o["name"], o["class"],
                         *(f"{v:.6f}" for v in numbers), int(o["box"] is not None)])
    return out.getvalue()
