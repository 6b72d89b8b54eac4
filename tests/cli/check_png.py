#!/usr/bin/python3
"""Reads each PNG back with matplotlib's image reader (not ours) and checks it is a picture:
check_png.py MIN_HEIGHT MIN_WIDTH FILE...: three channels at least MIN_HEIGHT x MIN_WIDTH pixels,
not blank (pixel spread), under 400 kB. Prints each file's size; exits 1 naming the first that
is not."""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as image  # noqa: E402

min_height, min_width = int(sys.argv[1]), int(sys.argv[2])
for path in sys.argv[3:]:
    a = image.imread(path)
    name = os.path.basename(path)
    if a.ndim != 3 or a.shape[0] < min_height or a.shape[1] < min_width:
        sys.exit(f"{path}: {a.shape} is not a picture of at least {min_height} x {min_width}")
    if a.std() <= 0.01:
        sys.exit(f"{path}: blank")
    if os.path.getsize(path) >= 400_000:
        sys.exit(f"{path}: {os.path.getsize(path)} bytes, too large for docs/")
    print(name, a.shape[1], "x", a.shape[0])
