"""The crop proxy: a small CNN told drones, birds and background apart on 48-pixel crops (``crops``),
trained on one set and scored on another, on the CPU with PyTorch.

Training is deterministic for a seed (one thread order, deterministic kernels, a seeded generator for
the batches and every augmentation). The augmentation is the usual photometric one, drawn per crop and
epoch: brightness (x0.6..1.4), contrast (x0.6..1.4), saturation (x0.5..1.5), a Gaussian blur of
sigma 0..1.2 px, Gaussian noise of sigma 0..8 levels, JPEG at quality 30..95, and a horizontal flip.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import torch
from torch import nn

from blendgen.sim2real.crops import LABELS, Crops
from blendgen.sim2real.yolo_sets import clip_folds


@dataclass(frozen=True)
class TrainingSettings:
    epochs: int = 30
    batch_size: int = 64
    learning_rate: float = 2e-3
    weight_decay: float = 1e-4
    augment: bool = True


def network(classes: int = len(LABELS)) -> nn.Module:
    """Four 3x3 convolution blocks (32, 64, 96, 128 channels), each halving the crop, then a linear layer
    on the globally averaged features."""
    layers, channels = [], 3
    for width in (32, 64, 96, 128):
        layers += [nn.Conv2d(channels, width, 3, padding=1, bias=False), nn.BatchNorm2d(width), nn.ReLU(),
                   nn.MaxPool2d(2)]
        channels = width
    return nn.Sequential(*layers, nn.AdaptiveAvgPool2d(1), nn.Flatten(), nn.Linear(channels, classes))


def _augment(images: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    out = np.empty_like(images)
    for i, image in enumerate(images):
        x = image.astype(np.float32)
        x = x * rng.uniform(0.6, 1.4)
        mean = x.mean()
        x = (x - mean) * rng.uniform(0.6, 1.4) + mean
        grey = x.mean(axis=2, keepdims=True)
        x = grey + (x - grey) * rng.uniform(0.5, 1.5)
        sigma = rng.uniform(0, 1.2)
        if sigma > 0.3:
            x = cv2.GaussianBlur(x, (0, 0), sigma)
        x = x + rng.normal(0, rng.uniform(0, 8), x.shape).astype(np.float32)
        x = np.clip(x + 0.5, 0, 255).astype(np.uint8)
        _, jpeg = cv2.imencode(".jpg", x, [cv2.IMWRITE_JPEG_QUALITY, int(rng.integers(30, 96))])
        x = cv2.imdecode(jpeg, cv2.IMREAD_UNCHANGED)
        out[i] = x[:, ::-1] if rng.random() < 0.5 else x
    return out


def _tensor(images: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(np.ascontiguousarray(images)).permute(0, 3, 1, 2).float().div_(255).sub_(0.5)


def train(crops: Crops, seed: int = 0, settings: TrainingSettings = TrainingSettings()) -> nn.Module:
    """A network trained on ``crops`` with class-balanced cross entropy."""
    torch.manual_seed(seed)
    torch.use_deterministic_algorithms(True)
    rng = np.random.default_rng(seed)
    model = network()
    counts = np.bincount(crops.labels, minlength=len(LABELS)).astype(np.float64)
    weights = torch.tensor(len(crops) / (len(LABELS) * np.maximum(counts, 1)), dtype=torch.float32)
    loss = nn.CrossEntropyLoss(weight=weights)
    optimiser = torch.optim.AdamW(model.parameters(), lr=settings.learning_rate, weight_decay=settings.weight_decay)
    steps = settings.epochs * int(np.ceil(len(crops) / settings.batch_size))
    schedule = torch.optim.lr_scheduler.OneCycleLR(optimiser, settings.learning_rate, total_steps=steps)
    labels = torch.from_numpy(crops.labels).long()
    model.train()
    for _ in range(settings.epochs):
        order = rng.permutation(len(crops))
        for start in range(0, len(order), settings.batch_size):
            batch = order[start:start + settings.batch_size]
            images = _augment(crops.images[batch], rng) if settings.augment else crops.images[batch]
            optimiser.zero_grad()
            loss(model(_tensor(images)), labels[batch]).backward()
            optimiser.step()
            schedule.step()
    return model


@torch.no_grad()
def predict(model: nn.Module, crops: Crops, batch_size: int = 256) -> np.ndarray:
    """Class probabilities (N, 3) of every crop."""
    model.eval()
    out = [torch.softmax(model(_tensor(crops.images[i:i + batch_size])), dim=1).numpy()
           for i in range(0, len(crops), batch_size)]
    return np.concatenate(out).astype(np.float64)


def cross_validated(crops: Crops, seed: int = 0, settings: TrainingSettings = TrainingSettings(),
                    folds: int = 2) -> np.ndarray:
    """Probabilities of every crop from a network that never saw its group (clip): each fold of
    ``yolo_sets.clip_folds`` is predicted by a network trained on the others."""
    fold = np.array(clip_folds(crops.groups, folds))
    probabilities = np.zeros((len(crops), len(LABELS)))
    for k in range(folds):
        model = train(crops.take(fold != k), seed=seed + k, settings=settings)
        probabilities[fold == k] = predict(model, crops.take(fold == k))
    return probabilities
