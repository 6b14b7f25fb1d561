"""Turn rendered sequences (``renders/<seq>/``) into the dataset layout of README ("Dataset layout")."""

from blendgen.export.dataset import export_dataset
from blendgen.export.sequence import export_sequence

__all__ = ["export_dataset", "export_sequence"]
