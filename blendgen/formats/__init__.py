"""Dataset file formats (flow, depth, camera, disparity, masks): pure NumPy/OpenCV readers and writers."""
