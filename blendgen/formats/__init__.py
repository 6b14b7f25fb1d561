"""File formats (flow, depth, camera, disparity, masks, Spring, npz) and file integrity: NumPy/OpenCV/h5py
readers and writers, and the standard-library-only modules the Blender side uses (npz, integrity)."""
