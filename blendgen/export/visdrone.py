"""VisDrone-MOT rows ``frame,id,left,top,w,h,score,category,truncation,occlusion`` (``visdrone/<seq>.txt``).

Boxes are 1-based (``conventions.one_based_box``). Drones get the VisDrone category of ``classes``
(11, "others": its taxonomy has no drone class; the official MOT toolkit scores only pedestrian, car,
van, truck and bus, so remap before using it), score 1; birds and aircraft category 0 ("ignored regions"), score 0.
Truncation: 0 none, 1 partial. Occlusion: 0 none (< 1%), 1 partial (1-50%), 2 heavy (> 50%).
"""

from __future__ import annotations

from blendgen.conventions import one_based_box
from blendgen.export.classes import BY_NAME


def occlusion_level(occlusion: float) -> int:
    return 0 if occlusion < 0.01 else 1 if occlusion <= 0.5 else 2


def visdrone_text(labels: dict) -> str:
    rows = sorted((o["frame"], o["id"], o) for o in labels["objects"] if o["box"] is not None)
    return "".join(
        f"{frame},{drone},{b[0]},{b[1]},{b[2]},{b[3]},{int(c.scored)},{c.visdrone},"
        f"{int(o['truncation'] > 0)},{occlusion_level(o['occlusion'])}\n"
        for frame, drone, o in rows for b in [one_based_box(o["box"])] for c in [BY_NAME[o["class"]]]
    )
