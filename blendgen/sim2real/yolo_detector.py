"""The detector stage of the sim-to-real benchmark: ultralytics YOLOv8n trained from scratch (no
pretrained weights can be downloaded here) on native-scale tiles, run on full real frames, scored by
``detection.score_detections``.

Both the synthetic-only detector and the real-trained reference learn from tiles of ``imgsz`` pixels
cut at the frames' own scale (``tiles``), so neither sees objects resized; both run on the whole real
frames at 640 pixels; the synthetic-only detector's tight boxes are ``loosened`` to the real set's
convention before scoring. The reference is trained and scored over the same two folds of clips as the crop
proxy's, each fold scored by a detector that never saw its clips, for as many gradient steps as the
synthetic-only detector took: the same training budget, however many tiles each set has.
"""

from __future__ import annotations

import shutil
import time
from pathlib import Path

import cv2
import numpy as np
import yaml

from blendgen.sim2real.detection import CATEGORIES, Detection, loosened, score_detections
from blendgen.sim2real.yolo_sets import YoloSet, clip_folds


def write_tiles(dataset: YoloSet, folder: Path, size: int, seed: int) -> Path:
    """A YOLO set of ``size`` x ``size`` tiles of ``dataset`` (images no larger are kept whole): per
    object a tile holding it at a seeded random offset, plus one random tile per image; a box is kept
    where at least half of it lies in the tile (clipped to it). Returns its data.yaml (``val``: one tile)."""
    names = dict(dataset.names)
    index_of = {name: k for k, name in names.items()}
    (folder / "images" / "train").mkdir(parents=True, exist_ok=True)
    (folder / "labels" / "train").mkdir(parents=True, exist_ok=True)
    for index, item in enumerate(dataset.images):
        image = cv2.imread(str(item.path), cv2.IMREAD_COLOR)
        rng = np.random.default_rng([seed, index])
        tw, th = min(size, item.width), min(size, item.height)
        corners = [(0, 0)]  # an image that fits is its own tile
        if (tw, th) != (item.width, item.height):
            corners = []
            for x, y, w, h in item.boxes:
                lo_x, hi_x = max(0, x + w - tw), min(x, item.width - tw)
                lo_y, hi_y = max(0, y + h - th), min(y, item.height - th)
                corners.append((rng.uniform(lo_x, max(lo_x, hi_x)), rng.uniform(lo_y, max(lo_y, hi_y))))
            corners.append((rng.uniform(0, item.width - tw), rng.uniform(0, item.height - th)))
        for k, (x0, y0) in enumerate(corners):
            x0, y0 = int(x0), int(y0)
            lines = []
            for (x, y, w, h), name in zip(item.boxes, item.classes):
                cx0, cy0 = max(x, x0), max(y, y0)
                cx1, cy1 = min(x + w, x0 + tw), min(y + h, y0 + th)
                if cx1 <= cx0 or cy1 <= cy0 or (cx1 - cx0) * (cy1 - cy0) < 0.5 * w * h:
                    continue
                lines.append(f"{index_of[name]} {((cx0 + cx1) / 2 - x0) / tw:.6f} {((cy0 + cy1) / 2 - y0) / th:.6f} "
                             f"{(cx1 - cx0) / tw:.6f} {(cy1 - cy0) / th:.6f}\n")
            stem = f"{index:05d}_{item.path.stem}_t{k}"  # final-pass frames of all sequences share names
            cv2.imwrite(str(folder / "images" / "train" / f"{stem}.png"), image[y0:y0 + th, x0:x0 + tw])
            (folder / "labels" / "train" / f"{stem}.txt").write_text("".join(lines))
    # ultralytics validates once after training even with val=False: one tile keeps that cheap
    first = min((folder / "images" / "train").iterdir())
    for kind, source in (("images", first), ("labels", folder / "labels" / "train" / f"{first.stem}.txt")):
        (folder / kind / "val").mkdir(exist_ok=True)
        shutil.copyfile(source, folder / kind / "val" / source.name)
    data = folder / "data.yaml"
    data.write_text(yaml.safe_dump({"path": str(folder.resolve()), "train": "images/train", "val": "images/val",
                                    "names": names}, sort_keys=False))
    return data


def tile_count(data: Path) -> int:
    return len(list((data.parent / "images" / "train").iterdir()))


def train(data: Path, folder: Path, args, epochs: int):
    from ultralytics import YOLO

    model = YOLO("yolov8n.yaml")  # architecture only: trained from scratch
    model.train(data=str(data), epochs=epochs, imgsz=args.detector_imgsz, device=args.device,
                seed=args.seed, deterministic=True, workers=0, pretrained=False, amp=False, plots=False,
                val=False, project=str(folder.resolve()), name="run", exist_ok=True, verbose=False)
    return model


def detect(model, dataset: YoloSet, images: list[int], device) -> list[Detection]:
    names = model.names
    detections = []
    for i in images:
        result = model.predict(str(dataset.images[i].path), imgsz=640, conf=0.001, max_det=100, device=device,
                               verbose=False)[0]
        for (x0, y0, x1, y1), score, cls in zip(result.boxes.xyxy.tolist(), result.boxes.conf.tolist(),
                                                result.boxes.cls.tolist()):
            if names[int(cls)] in CATEGORIES:
                detections.append(Detection(i, (x0, y0, x1 - x0, y1 - y0), score, names[int(cls)]))
    return detections


def _fold_set(dataset: YoloSet, keep: list[int]) -> YoloSet:
    return YoloSet(dataset.root, dataset.names, tuple(dataset.images[i] for i in keep))


def benchmark(synthetic: YoloSet, reals: dict[str, YoloSet], args, seconds: dict, curves: dict) -> dict:
    """Train, run and score both detectors; fills ``seconds`` and ``curves`` {(real, model): {key: curve}}."""
    work = args.out / "detector"
    start = time.perf_counter()
    data = write_tiles(synthetic, work / "synthetic_tiles", args.detector_imgsz, args.seed)
    model = train(data, work / "synthetic", args, args.detector_epochs)
    seconds["detector_train"] = round(time.perf_counter() - start, 1)
    scores = {"synthetic": {}, "reference": {}}
    start = time.perf_counter()
    for name, real in reals.items():
        found = detect(model, real, list(range(len(real.images))), args.device)  # tight boxes, as it learnt
        scored = score_detections(real, loosened(found, args.real_box_padding), box_padding=args.real_box_padding)
        scores["synthetic"][name], curves[(name, "synthetic")] = scored["figures"], scored["curves"]
    seconds["detector_run"] = round(time.perf_counter() - start, 1)
    if args.no_reference:
        return {"model": "yolov8n from scratch", "epochs": args.detector_epochs, "imgsz": args.detector_imgsz,
                "scores": scores}

    start = time.perf_counter()
    name, real = next(iter(reals.items()))
    fold = clip_folds([im.group for im in real.images])
    detections, reference_epochs = [], []
    for k in range(2):
        held = [i for i, f in enumerate(fold) if f == k]
        rest = [i for i, f in enumerate(fold) if f != k]
        fold_data = write_tiles(_fold_set(real, rest), work / f"reference_tiles_{k}", args.detector_imgsz, args.seed)
        epochs = max(1, round(args.detector_epochs * tile_count(data) / tile_count(fold_data)))
        reference_epochs.append(epochs)
        detections += detect(train(fold_data, work / f"reference_{k}", args, epochs), real, held, args.device)
    scored = score_detections(real, detections, box_padding=args.real_box_padding)
    scores["reference"][name], curves[(name, "reference")] = scored["figures"], scored["curves"]
    seconds["detector_reference"] = round(time.perf_counter() - start, 1)
    return {"model": "yolov8n from scratch", "epochs": args.detector_epochs, "reference_epochs": reference_epochs,
            "imgsz": args.detector_imgsz, "scores": scores}
