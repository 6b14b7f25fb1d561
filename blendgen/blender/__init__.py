"""The Blender side: the only subpackage that imports bpy.

Nothing here may import PyYAML, OpenCV or OpenEXR: it must run inside an official Blender's bundled
Python (``blender -b -P blendgen/blender/entry.py -- RECIPE -o DIR``).
"""
