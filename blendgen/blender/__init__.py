"""The Blender side: the only subpackage that imports bpy.

Nothing here may import OpenCV or OpenEXR: it must run inside an official Blender's bundled Python
(``blender -b -P blendgen/blender/entry.py -- RECIPE -o DIR``), which has numpy and, once
``blendgen setup-blender`` installed it, PyYAML.
"""
