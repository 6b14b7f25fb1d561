"""blendgen: synthetic drone-perception datasets rendered with Blender Cycles."""

__version__ = "0.1.0"


def bpy_version() -> str | None:
    """The installed bpy wheel's version, read from its package metadata without importing bpy (which starts
    Blender); None without one."""
    import importlib.metadata

    try:
        return importlib.metadata.version("bpy")
    except importlib.metadata.PackageNotFoundError:
        return None
