"""blendgen: synthetic drone-perception datasets rendered with Blender Cycles."""

__version__ = "0.1.0"
