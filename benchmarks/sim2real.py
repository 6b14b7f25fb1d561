"""Does a model trained on blendgen images alone find real drones? The sim-to-real benchmark
(docs/sim2real.md).

It renders (or reuses) a training set from a batch recipe (default ``recipes/sim2real.yaml``) with
``blendgen batch``, then

1. proxy (always): a small CNN learns drone / bird / background from 48-pixel crops of the rendered
   set (its final-pass images where the recipe has the final pass: motion blur and the sensor) (``blendgen.sim2real``) and is scored on the crops of each real set (``--real DIR``, YOLO
   layout); as the reference, the same network trained on real crops: ``--reference-train DIR``, or
   the first real set cross-validated over two folds of its clips (never split by frame);
2. detector (``--detector``): ultralytics YOLOv8n trained from scratch (no pretrained weights can be
   downloaded here) on the rendered frames at their native scale, run on the full real frames, scored
   with pycocotools at IoU 0.1, 0.25 and 0.5; as the reference, the same detector trained on real
   frames over the same two folds of clips, for as many gradient steps;
3. prints one JSON line last (every figure, the recipe hash, frames rendered, seconds per stage) and
   writes ``sim2real.md`` and PR-curve plots beside it in ``--out``.

Everything is seeded by ``--seed``: the same command gives the same JSON, timings aside.

    .venv-bpy4.5.17/bin/python benchmarks/sim2real.py --real ../shared/real_drones_dev
    .venv-bpy4.5.17/bin/python benchmarks/sim2real.py --real ../shared/real_drones_dev --detector [--device 0]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


from blendgen.errors import UserError  # noqa: E402
from blendgen.orchestrate.manifest import recipe_hash as fingerprint  # noqa: E402
from blendgen.recipe.yamlio import load_yaml  # noqa: E402
from blendgen.sim2real.crops import LABELS, cut_crops  # noqa: E402
from blendgen.sim2real.detection import IOU_THRESHOLDS  # noqa: E402
from blendgen.sim2real.metrics import bootstrap_intervals, classification_scores  # noqa: E402
from blendgen.sim2real.yolo_sets import YoloSet, parse_box_padding, read_yolo_set  # noqa: E402

# real_drones_dev's README: a drone box of 33 x 26 px holds a drone of about 10 x 6, a bird box of 26 x 26
# px a bird of about 4 x 4
REAL_BOX_PADDING = {"drone": 3.3, "bird": 6.5}


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    parser.add_argument("--recipe", type=Path, default=REPO / "recipes" / "sim2real.yaml", help="batch recipe")
    parser.add_argument("--count", type=int,
                        help="sequences drawn from it (default 24; with --detector 48: the detector learns from more scenes)")
    parser.add_argument("--seed", type=int, default=0, help="the batch seed and every training seed")
    parser.add_argument("--out", type=Path, default=REPO / "out" / "sim2real", help="work and result folder")
    parser.add_argument("--dataset", type=Path, help="an already rendered dataset to use instead of rendering")
    parser.add_argument("--real", type=Path, action="append", required=True, metavar="DIR",
                        help="a real YOLO set to score on (repeatable)")
    parser.add_argument("--real-box-padding", type=parse_box_padding, default=REAL_BOX_PADDING, metavar="K",
                        help="how many times the object the real boxes are: one factor, or one per class "
                             "(default drone=3.3,bird=6.5: real_drones_dev's loose boxes, its README)")
    parser.add_argument("--reference-train", type=Path, metavar="DIR",
                        help="a real YOLO set to train the reference on (default: the first --real, by clip folds)")
    parser.add_argument("--no-reference", action="store_true",
                        help="skip the real-trained references (they depend on the real set and the seed alone)")
    parser.add_argument("--epochs", type=int, default=30, help="crop-classifier epochs")
    parser.add_argument("--detector", action="store_true", help="also train and score the YOLO detector")
    parser.add_argument("--detector-epochs", type=int, default=45,
                        help="the synthetic-only detector's (45 of 48 sequences' frames, 405 gradient steps: it and "
                             "its reference took 41-43 min on 2 cores, docs/sim2real.md)")
    parser.add_argument("--detector-imgsz", type=int, default=320, help="training size (the rendered frames' scale)")
    parser.add_argument("--device", default="cpu", help="the detector's device: cpu, 0, 0,1 ...")
    parser.add_argument("--threads", type=int, default=2, help="PyTorch CPU threads (fixed for determinism)")
    args = parser.parse_args()
    if args.count is None:
        args.count = 48 if args.detector else 24
    return args


def render(args) -> tuple[Path, float]:
    """The rendered dataset (rendering it unless given or already complete) and the seconds it took."""
    if args.dataset:
        return args.dataset, 0.0
    dataset = args.out / "dataset"
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "blendgen", "batch", str(args.recipe), "--count", str(args.count),
                    "--seed", str(args.seed), "-o", str(dataset)], check=True, cwd=REPO)
    return dataset, time.perf_counter() - start


def final_pass(synthetic: YoloSet, dataset: Path) -> YoloSet:
    """The set with each frame's final-pass image (``training/final/<seq>/``: motion blur and the sensor,
    docs/recipe.md "Final pass") in place of its clean one, where the sequence has one."""
    images = []
    for image in synthetic.images:
        seq, frame = image.path.stem.rsplit("_frame_", 1)
        final = sorted((dataset / "training" / "final" / seq).glob(f"frame_{frame}.*"))
        images.append(dataclasses.replace(image, path=final[0]) if final else image)
    return dataclasses.replace(synthetic, images=tuple(images))


def recipe_hash(args) -> str:
    """A fingerprint of the batch: the recipe as read (its comments and layout aside), count and seed."""
    data, _ = load_yaml(str(args.recipe))
    return fingerprint({"recipe": data, "count": args.count, "seed": args.seed})


def timed(seconds: dict, stage: str, function, *a, **kw):
    start = time.perf_counter()
    result = function(*a, **kw)
    seconds[stage] = round(time.perf_counter() - start, 1)
    return result


def proxy(args, synthetic, reals, seconds) -> dict:
    from blendgen.sim2real import proxy as cnn

    settings = cnn.TrainingSettings(epochs=args.epochs)
    train_crops = timed(seconds, "crops", cut_crops, synthetic, box_padding=1.0, seed=args.seed)
    real_crops = {name: cut_crops(s, box_padding=args.real_box_padding, seed=args.seed) for name, s in reals.items()}
    model = timed(seconds, "proxy_train", cnn.train, train_crops, seed=args.seed, settings=settings)

    def scores(probabilities, crops, versus=None):
        return {**classification_scores(probabilities, crops.labels, crops.object_px),
                "intervals": bootstrap_intervals(probabilities, crops.labels, crops.groups, versus=versus,
                                                 seed=args.seed)}

    synthetic = {name: cnn.predict(model, c) for name, c in real_crops.items()}
    reference, protocol = {}, None
    if not args.no_reference:
        start = time.perf_counter()
        if args.reference_train:
            reference_crops = cut_crops(read_yolo_set(args.reference_train), box_padding=args.real_box_padding,
                                        seed=args.seed)
            trained = cnn.train(reference_crops, seed=args.seed, settings=settings)
            reference = {name: cnn.predict(trained, c) for name, c in real_crops.items()}
            protocol = f"trained on {args.reference_train}"
        else:
            name, crops = next(iter(real_crops.items()))
            reference = {name: cnn.cross_validated(crops, seed=args.seed, settings=settings)}
            protocol = f"{name} in two folds of its clips, each scored by a network trained on the other"
        seconds["proxy_reference"] = round(time.perf_counter() - start, 1)
    out = {"train_crops": {name: int((train_crops.labels == k).sum()) for k, name in enumerate(LABELS)},
           "synthetic": {name: scores(p, real_crops[name], versus=reference.get(name))
                         for name, p in synthetic.items()}}
    if reference:
        out["reference"] = {name: scores(p, real_crops[name]) for name, p in reference.items()}
        out["reference_protocol"] = protocol
    return out


def main() -> int:
    args = parse_args()
    os.environ.setdefault("YOLO_OFFLINE", "1")
    import torch

    torch.set_num_threads(args.threads)
    args.out.mkdir(parents=True, exist_ok=True)
    seconds: dict[str, float] = {}
    dataset, seconds["render"] = render(args)
    synthetic = final_pass(read_yolo_set(dataset / "yolo"), dataset)
    reals = {path.name: read_yolo_set(path) for path in args.real}
    result = {"benchmark": "sim2real", "recipe": str(args.recipe), "recipe_hash": recipe_hash(args),
              "count": args.count, "seed": args.seed, "frames_rendered": len(synthetic.images),
              "real_sets": {name: len(s.images) for name, s in reals.items()}, "real_box_padding": args.real_box_padding}
    result["proxy"] = proxy(args, synthetic, reals, seconds)
    if args.detector:
        from blendgen.sim2real import yolo_detector

        curves = {}
        result["detector"] = yolo_detector.benchmark(synthetic, reals, args, seconds, curves)
        write_plots(args.out, curves)
    result["summary"] = summary(result)
    result["seconds"] = seconds
    (args.out / "sim2real.md").write_text(markdown(result))
    (args.out / "sim2real.json").write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, sort_keys=True))
    return 0


def summary(result: dict) -> dict:
    """The headline figures on the first real set and the issue's targets for them: the synthetic-only
    proxy at least as accurate as the real-trained one, AUC drone-vs-bird >= 0.90, drone recall >= 0.75;
    detector AP@0.1 >= 0.5 for drones and >= 0.9 x the real-trained detector's (Wisniewski et al. 2024:
    0.970 / 0.978 on MAV-Vid)."""
    real = next(iter(result["real_sets"]))
    if "reference" not in result["proxy"]:
        return {"real_set": real, "proxy": result["proxy"]["synthetic"][real]}
    synthetic, reference = result["proxy"]["synthetic"][real], result["proxy"]["reference"][real]
    out = {"real_set": real, "proxy_accuracy": synthetic["accuracy"], "proxy_reference_accuracy": reference["accuracy"],
           "proxy_accuracy_minus_reference": synthetic["intervals"]["difference"]["accuracy"],
           "proxy_auc_drone_vs_background": synthetic["auc_drone_vs_background"],
           "proxy_auc_drone_vs_bird": synthetic["auc_drone_vs_bird"], "proxy_drone_recall": synthetic["recall"]["drone"]}
    targets = {"proxy_accuracy_at_least_reference": (synthetic["accuracy"] or 0) >= (reference["accuracy"] or 0),
               "proxy_auc_drone_vs_bird_0.90": (synthetic["auc_drone_vs_bird"] or 0) >= 0.90,
               "proxy_drone_recall_0.75": (synthetic["recall"]["drone"] or 0) >= 0.75}
    if "detector" in result:
        ap = result["detector"]["scores"]["synthetic"][real]["drone@0.1"]["ap"] or 0.0
        ap_reference = result["detector"]["scores"]["reference"][real]["drone@0.1"]["ap"] or 0.0
        out.update(detector_drone_ap_0_1=ap, detector_reference_drone_ap_0_1=ap_reference,
                   detector_ratio_to_reference=ap / ap_reference if ap_reference else None)
        targets.update({"detector_drone_ap_0.1_0.5": ap >= 0.5,
                        "detector_ratio_0.9": bool(ap_reference) and ap >= 0.9 * ap_reference})
    out["targets_met"] = targets
    return out


def write_plots(out: Path, curves: dict) -> None:
    """One PR-curve plot per real set and model: drones and birds at each IoU threshold."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    for (real, model), by_key in curves.items():
        figure, axis = plt.subplots(figsize=(5, 4), dpi=100)
        for key, (recall, precision) in sorted(by_key.items()):
            axis.plot(recall, precision, label=key, linestyle="-" if key.startswith("drone") else ":")
        axis.set(xlabel="recall", ylabel="precision", xlim=(0, 1), ylim=(0, 1.02), title=f"{model} on {real}")
        axis.legend(fontsize=8)
        figure.tight_layout()
        figure.savefig(out / f"pr_{real}_{model}.png")
        plt.close(figure)


FIGURE_NAMES = {"accuracy": "accuracy", "drone_recall": "drone recall", "auc_drone_vs_background": "AUC drone–background",
                "auc_drone_vs_bird": "AUC drone–bird"}


def _f(value, interval=None, signed=False) -> str:
    if value is None:
        return "–"
    number = f"{value:+.3f}" if signed else f"{value:.3f}"
    return number if interval is None else f"{number} [{interval[0]:.3f}, {interval[1]:.3f}]"


def markdown(result: dict) -> str:
    lines = [f"# sim2real: {result['recipe']} (hash {result['recipe_hash']}, {result['frames_rendered']} frames)", "",
             "## Crop proxy", "",
             "| real set | trained on | accuracy | recall drone | recall bird | recall background | "
             "AUC drone–background | AUC drone–bird | drones called birds |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    proxy = result["proxy"]
    for model in ("synthetic", "reference"):
        for real, s in proxy.get(model, {}).items():
            ci = s["intervals"]
            lines.append(f"| {real} | {model} | {_f(s['accuracy'], ci['accuracy'])} | "
                         f"{_f(s['recall']['drone'], ci['drone_recall'])} | "
                         f"{_f(s['recall']['bird'])} | {_f(s['recall']['background'])} | "
                         f"{_f(s['auc_drone_vs_background'], ci['auc_drone_vs_background'])} | "
                         f"{_f(s['auc_drone_vs_bird'], ci['auc_drone_vs_bird'])} | {_f(s['drones_called_birds'])} |")
    lines += ["", "In brackets: the central 95 % of a bootstrap over the real set's clips."]
    for real, s in proxy["synthetic"].items():
        if "difference" in s["intervals"]:
            lines.append(f"Synthetic minus reference on {real} (the same resamples): " + ", ".join(
                f"{FIGURE_NAMES[figure]} {_f(d['value'], d['interval'], signed=True)}"
                for figure, d in s["intervals"]["difference"].items()) + ".")
    lines += ["", f"Reference: {proxy.get('reference_protocol', 'skipped (--no-reference)')}."]
    if "detector" in result:
        lines += ["", "## Detector (YOLOv8n from scratch)", "",
                  "| real set | trained on | " + " | ".join(f"drone AP@{t:g}" for t in IOU_THRESHOLDS)
                  + " | AP@0.1 small / medium / large | recall at best F1 | bird AP@0.1 | drones as birds |",
                  "| --- | --- |" + " --- |" * (len(IOU_THRESHOLDS) + 4)]
        for model, by_real in result["detector"]["scores"].items():
            for real, f in by_real.items():
                size = f["drone@0.1"]["ap_by_size"]
                best = f["drone@0.1"]["f1_optimal"] or {}
                lines.append(f"| {real} | {model} | " + " | ".join(_f(f[f'drone@{t:g}']['ap']) for t in IOU_THRESHOLDS)
                             + f" | {_f(size['small'])} / {_f(size['medium'])} / {_f(size['large'])} | "
                             f"{_f(best.get('recall'))} | {_f(f['bird@0.1']['ap'])} | "
                             f"{_f(f['confusions']['drones_taken_for_birds'])} |")
    lines += ["", "Seconds: " + ", ".join(f"{k} {v:g}" for k, v in result["seconds"].items()), ""]
    return "\n".join(lines)


if __name__ == "__main__":
    try:
        sys.exit(main())
    except UserError as error:  # a bad set or option: one line, as blendgen's commands say it
        sys.exit(f"sim2real: error: {error}")
