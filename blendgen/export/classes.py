"""Object classes and the id each annotation format gives them: a new class is one more row here.

MOTChallenge's class column follows its own taxonomy, which TrackEval's ``MotChallenge2DBox`` applies:
only class 1 (its "pedestrian") is scored; gt boxes of its distractor classes (2, 7, 8, 12) are not
scored and tracker boxes matched to them are dropped; tracker rows may name no class above 1. Drones,
the objects to track, are therefore class 1. VisDrone has no drone class: 11 is its "others".
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ObjectClass:
    name: str
    coco: int  # COCO category_id
    yolo: int  # YOLO class index (data.yaml ``names``)
    mot: int  # MOTChallenge class column
    visdrone: int  # VisDrone object_category


DRONE = ObjectClass("drone", coco=1, yolo=0, mot=1, visdrone=11)
CLASSES = (DRONE,)
