"""Writes what Pixar's USD computes for the corpus files that load (usd-core 26.11):

    pip install usd-core==26.11 && python3 tests/data/bad/make_refs.py

`non_finite.usda.ref.json`: each prim's world matrix (USD's 16 numbers, row by row; NaN and
infinities as "nan", "inf", "-inf") at times 1, 1.5 and 2, and the non-finite parameters as USD
reads them. Run it again after editing the file, and commit its output.
"""

import json
import math
import os

from pxr import Usd, UsdGeom

HERE = os.path.dirname(os.path.abspath(__file__))


def number(x):
    x = float(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return x


def main():
    stage = Usd.Stage.Open(os.path.join(HERE, "non_finite.usda"))
    worlds = {}
    for time in (1.0, 1.5, 2.0):
        cache = UsdGeom.XformCache(time)
        for prim in stage.Traverse():
            m = cache.GetLocalToWorldTransform(prim)
            worlds.setdefault(str(prim.GetPath()), {})[str(time)] = [
                number(m[r][c]) for r in range(4) for c in range(4)
            ]
    camera = stage.GetPrimAtPath("/World/Cam")
    light = stage.GetPrimAtPath("/World/Light")
    params = {
        "focalLength": number(camera.GetAttribute("focalLength").Get()),
        "horizontalAperture": number(camera.GetAttribute("horizontalAperture").Get()),
        "intensity": number(light.GetAttribute("inputs:intensity").Get()),
        "radius": number(light.GetAttribute("inputs:radius").Get()),
    }
    with open(os.path.join(HERE, "non_finite.usda.ref.json"), "w") as out:
        json.dump({"worlds": worlds, "params": params}, out, sort_keys=True)
        out.write("\n")


main()
