"""Endless cyclic animation: one keyed period, repeated for ever by a Cycles F-modifier.

The keys of one period are linear and the modifier repeats them with offset before and after the keyed
range, so the animation runs for any sequence length: a propeller keys one revolution (each repetition
goes on from where the last ended: it keeps turning); a period that ends where it starts (a wing beat)
repeats unchanged.
"""

from blendgen.blender.compat import fcurves


def loop(obj, data_path, index, keys):
    """Key ``obj.<data_path>[index]`` at ``keys`` ((frame, value), one period) and repeat it for ever."""
    for frame, value in keys:
        getattr(obj, data_path)[index] = value
        obj.keyframe_insert(data_path, index=index, frame=frame)
    curve = next(c for c in fcurves(obj) if c.data_path == data_path and c.array_index == index)
    for key in curve.keyframe_points:
        key.interpolation = "LINEAR"
    cycles = curve.modifiers.new("CYCLES")
    cycles.mode_before = cycles.mode_after = "REPEAT_OFFSET"
