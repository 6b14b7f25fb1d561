"""Object classes and the id each annotation format gives them: a new class is one more row here.

MOTChallenge's class column follows its own taxonomy, which TrackEval's ``MotChallenge2DBox`` applies:
only class 1 (its "pedestrian") is scored; gt boxes of its distractor classes (2, 7, 8, 12) are not
scored and tracker boxes matched to them are dropped; tracker rows may name no class above 1. Drones,
the objects to track, are therefore class 1; birds and aircraft (airplanes, helicopters, gliders, balloons,
kites) are class 8, its "distractor": a tracker is scored on the drones, neither rewarded nor penalised for
boxes on them. MOT's taxonomy has four distractor classes, fewer than blendgen's six, and TrackEval treats
them alike, so all share 8; COCO and YOLO, the formats detectors train on, give each its own id. VisDrone
has none of these classes: drones are 11 ("others"), the distractors 0 ("ignored regions": its toolkit
discards detections there too). An object that is not ``scored`` (the distractors) has 0 in MOT's
"consider" column and in VisDrone's score column, as those formats mark boxes that evaluation ignores.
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
    scored: bool  # whether tracking and detection benchmarks score it (else they ignore it)


DRONE = ObjectClass("drone", coco=1, yolo=0, mot=1, visdrone=11, scored=True)
BIRD = ObjectClass("bird", coco=2, yolo=1, mot=8, visdrone=0, scored=False)
# the aircraft kinds (blendgen/recipe/aircraft.py)
AIRCRAFT = tuple(ObjectClass(name, coco=3 + k, yolo=2 + k, mot=8, visdrone=0, scored=False)
                 for k, name in enumerate(("airplane", "helicopter", "glider", "balloon", "kite")))
CLASSES = (DRONE, BIRD, *AIRCRAFT)
BY_NAME = {c.name: c for c in CLASSES}
