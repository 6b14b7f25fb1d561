"""Sim-to-real evaluation: does a model trained on blendgen images work on real footage?

Pure Python on top of exported datasets (it never reaches back into rendering): ``yolo_sets`` reads
labelled image sets in ultralytics' YOLO layout (a blendgen dataset's ``yolo/`` or a real set),
``crops`` cuts object and background crops from them, ``proxy`` trains and scores the small crop
classifier (PyTorch), ``detection`` scores a detector's boxes with pycocotools. ``benchmarks/sim2real.py``
puts them together (docs/sim2real.md).
"""
