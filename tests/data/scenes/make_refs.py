"""Writes the reference results of the scenes in this folder with Pixar's USD (usd-core).

    pip install usd-core==26.11 && python3 tests/data/scenes/make_refs.py

For each scene it writes `<name>.ref.json` (what USD computes: prims in traversal order,
world matrices, visibility, purpose, bound materials, mesh data and primvars, camera and light
parameters, material networks as UsdImaging builds them) and binary copies: `<name>.usdc` (the
root layer in crate format, its arcs unchanged) and `<name>.usdz` (the root layer and every
layer it uses, packaged). The tests compare what hydra-scene-io reads from all three against
the reference. Run it again after editing a scene, and commit its outputs.
"""

import json
import os
import shutil
import tempfile

from pxr import Gf, Sdf, Usd, UsdGeom, UsdShade, UsdUtils, Vt

HERE = os.path.dirname(os.path.abspath(__file__))
SCENES = ["shading.usda", os.path.join("composition", "root.usda")]

# USD attribute names to the Hydra parameter names hydra-scene-io serves them under.
CAMERA = {
    "projection": "projection",
    "focalLength": "focalLength",
    "horizontalAperture": "horizontalAperture",
    "verticalAperture": "verticalAperture",
    "horizontalApertureOffset": "horizontalApertureOffset",
    "verticalApertureOffset": "verticalApertureOffset",
    "clippingRange": "clippingRange",
    "fStop": "fStop",
    "focusDistance": "focusDistance",
    "shutter:open": "shutterOpen",
    "shutter:close": "shutterClose",
    "exposure": "exposure",
}
LIGHT = {
    "inputs:intensity": "intensity",
    "inputs:exposure": "exposure",
    "inputs:color": "color",
    "inputs:radius": "radius",
    "inputs:angle": "angle",
    "inputs:width": "width",
    "inputs:height": "height",
    "inputs:length": "length",
    "inputs:normalize": "normalize",
    "inputs:enableColorTemperature": "enableColorTemperature",
    "inputs:colorTemperature": "colorTemperature",
    "inputs:texture:file": "textureFile",
}
ROLES = {
    "Point": "point",
    "Normal": "normal",
    "Vector": "vector",
    "Color": "color",
    "TextureCoordinate": "textureCoordinate",
}


def plain(value):
    """A USD value as JSON: numbers, lists of numbers (vectors flattened), strings."""
    if value is None:
        return None
    if isinstance(value, Sdf.AssetPath):
        return value.path
    if isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, (Gf.Vec2f, Gf.Vec3f, Gf.Vec4f, Gf.Vec2d, Gf.Vec3d, Gf.Vec4d)):
        return [float(x) for x in value]
    if hasattr(value, "__len__"):
        out = []
        for item in value:
            item = plain(item)
            out.extend(item if isinstance(item, list) else [item])
        return out
    return str(value)


def matrix(m):
    return [float(m[r][c]) for r in range(4) for c in range(4)]


def primvars_of(prim):
    out = []
    for primvar in UsdGeom.PrimvarsAPI(prim).GetPrimvarsWithValues():
        out.append(
            {
                "name": primvar.GetPrimvarName(),
                "interpolation": primvar.GetInterpolation(),
                "role": ROLES.get(primvar.GetTypeName().role, ""),
                "value": plain(primvar.Get()),
                "indices": plain(primvar.GetIndices()) if primvar.IsIndexed() else None,
            }
        )
    if prim.IsA(UsdGeom.PointBased):
        normals = prim.GetAttribute("normals")
        if normals.HasAuthoredValue() and not any(p["name"] == "normals" for p in out):
            out.append(
                {
                    "name": "normals",
                    "interpolation": UsdGeom.PointBased(prim).GetNormalsInterpolation(),
                    "role": "normal",
                    "value": plain(normals.Get()),
                    "indices": None,
                }
            )
    return sorted(out, key=lambda p: p["name"])


def network_of(material):
    terminals, nodes, queue = {}, {}, []
    for terminal in ("surface", "displacement", "volume"):
        output = material.GetOutput(terminal)
        if not output:
            continue
        for source in UsdShade.Utils.GetValueProducingAttributes(output):
            if source.GetPrim().IsA(UsdShade.Shader):
                name = source.GetName()[len("outputs:"):]
                terminals[terminal] = [str(source.GetPrim().GetPath()), name]
                queue.append(source.GetPrim())
    while queue:
        prim = queue.pop()
        path = str(prim.GetPath())
        if path in nodes:
            continue
        shader = UsdShade.Shader(prim)
        parameters, connections = {}, {}
        for shader_input in shader.GetInputs():
            name = shader_input.GetBaseName()
            sources = UsdShade.Utils.GetValueProducingAttributes(shader_input)
            source = sources[0] if sources else None
            if source is not None and UsdShade.Utils.GetType(source.GetName()) == UsdShade.AttributeType.Output:
                upstream = source.GetPrim()
                connections[name] = [str(upstream.GetPath()), source.GetName()[len("outputs:"):]]
                queue.append(upstream)
            else:
                value = source.Get() if source is not None else shader_input.Get()
                if value is not None:
                    parameters[name] = plain(value)
        nodes[path] = {
            "identifier": str(shader.GetShaderId() or ""),
            "parameters": parameters,
            "connections": connections,
        }
    return {"terminals": terminals, "nodes": nodes}


def reference(stage):
    cache = UsdGeom.XformCache(Usd.TimeCode.Default())
    prims = []
    for prim in stage.Traverse():
        entry = {"path": str(prim.GetPath()), "type": str(prim.GetTypeName())}
        if prim.IsA(UsdGeom.Xformable):
            entry["world"] = matrix(cache.GetLocalToWorldTransform(prim))
        if prim.IsA(UsdGeom.Imageable):
            imageable = UsdGeom.Imageable(prim)
            entry["visible"] = imageable.ComputeVisibility() != UsdGeom.Tokens.invisible
            entry["purpose"] = str(imageable.ComputePurpose())
        bindings = UsdShade.MaterialBindingAPI(prim)
        bound = {}
        for key, purpose in (("all", UsdShade.Tokens.allPurpose), ("preview", "preview"), ("full", "full")):
            material, _ = bindings.ComputeBoundMaterial(purpose)
            bound[key] = str(material.GetPath()) if material else None
        entry["material"] = bound
        if prim.IsA(UsdGeom.Mesh):
            mesh = UsdGeom.Mesh(prim)
            extent = mesh.GetExtentAttr().Get()
            entry["mesh"] = {
                "points": plain(mesh.GetPointsAttr().Get()) or [],
                "counts": plain(mesh.GetFaceVertexCountsAttr().Get()) or [],
                "indices": plain(mesh.GetFaceVertexIndicesAttr().Get()) or [],
                "orientation": str(mesh.GetOrientationAttr().Get()),
                "subdivision_scheme": str(mesh.GetSubdivisionSchemeAttr().Get()),
                "double_sided": bool(mesh.GetDoubleSidedAttr().Get()),
                "extent": plain(extent) if extent else None,
            }
        if prim.IsA(UsdGeom.Gprim):
            entry["primvars"] = primvars_of(prim)
        if prim.IsA(UsdGeom.Camera):
            entry["camera"] = {
                hydra: plain(prim.GetAttribute(name).Get())
                for name, hydra in CAMERA.items()
                if prim.GetAttribute(name).Get() is not None
            }
        if prim.HasAPI("LightAPI") or prim.GetTypeName().endswith("Light"):
            entry["light"] = {
                hydra: plain(prim.GetAttribute(name).Get())
                for name, hydra in LIGHT.items()
                if prim.GetAttribute(name) and prim.GetAttribute(name).Get() is not None
            }
        if prim.IsA(UsdShade.Material):
            entry["network"] = network_of(UsdShade.Material(prim))
        prims.append(entry)
    return {
        "format": "hydra-scene-ref/1",
        "usd_version": ".".join(str(v) for v in Usd.GetVersion()),
        "matrix_layout": "row-major 16 doubles of a USD row-vector matrix, at the default time",
        "prims": prims,
    }


def main():
    for scene in SCENES:
        source = os.path.join(HERE, scene)
        stem = source[: -len(".usda")]
        stage = Usd.Stage.Open(source)
        with open(stem + ".ref.json", "w") as out:
            json.dump(reference(stage), out, indent=1, sort_keys=True)
            out.write("\n")
        Sdf.Layer.FindOrOpen(source).Export(stem + ".usdc")
        # A .usdz opens its first file as the root; package from a temporary copy named
        # like the scene so relative arcs resolve inside the package.
        usdz = stem + ".usdz"
        if os.path.exists(usdz):
            os.remove(usdz)
        assert UsdUtils.CreateNewUsdzPackage(Sdf.AssetPath(source), usdz), scene
        print("wrote", os.path.relpath(stem, HERE), "(.ref.json, .usdc, .usdz)")


if __name__ == "__main__":
    main()
