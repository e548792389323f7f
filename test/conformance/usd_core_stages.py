#!/usr/bin/env python3
"""Writes USD stages with Pixar's own library (the usd-core package, module pxr), so that the
USD conformance test can read files that our writer did not produce.

usage: usd_core_stages.py SHAPES.json OUTDIR

SHAPES.json: {"shapes": [{name, points, counts, indices, creases, creaseSharpness, corners,
cornerSharpness, holes, uvs, uvIndices, boundary, triangles, creasing, faceVarying}]} (flat
lists, the cage as our OBJ reader gives it). For each shape: OUTDIR/NAME.usda and
OUTDIR/NAME.usdc, one Mesh /Shape authored through UsdGeom.Mesh. Then OUTDIR/features.usda
(and .usdc): an Xform hierarchy with translate / rotateXYZ / scale / orient / transform ops,
time-sampled points and ops, a crease chain with one sharpness and one with per-edge
sharpness, and OUTDIR/features.json: what USD itself computes for it (world-space points from
ComputeLocalToWorldTransform at the default time and at time codes 0, 2.5 and 10).
"""
import json
import sys

from pxr import Gf, Sdf, Usd, UsdGeom, Vt

BOUNDARY = {"none": "none", "edge-only": "edgeOnly", "edge-and-corner": "edgeAndCorner"}
FVAR = {"none": "none", "corners-only": "cornersOnly", "corners-plus1": "cornersPlus1",
        "corners-plus2": "cornersPlus2", "boundaries": "boundaries", "all": "all"}


def triples(flat, k):
    return [tuple(flat[i:i + k]) for i in range(0, len(flat), k)]


def author_shape(stage, path, s):
    mesh = UsdGeom.Mesh.Define(stage, path)
    mesh.CreatePointsAttr(Vt.Vec3fArray([Gf.Vec3f(*p) for p in triples(s["points"], 3)]))
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray(s["counts"]))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray(s["indices"]))
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.catmullClark)
    mesh.CreateInterpolateBoundaryAttr(BOUNDARY[s["boundary"]])
    mesh.CreateTriangleSubdivisionRuleAttr("smooth" if s["triangles"] == "smooth" else "catmullClark")
    mesh.CreateFaceVaryingLinearInterpolationAttr(FVAR[s["faceVarying"]])
    if s["creasing"] == "chaikin":
        mesh.GetPrim().CreateAttribute("ccsubdiv:creaseMethod", Sdf.ValueTypeNames.Token, True, Sdf.VariabilityUniform).Set("chaikin")
    if s["creaseSharpness"]:
        mesh.CreateCreaseIndicesAttr(Vt.IntArray(s["creases"]))
        mesh.CreateCreaseLengthsAttr(Vt.IntArray([2] * len(s["creaseSharpness"])))
        mesh.CreateCreaseSharpnessesAttr(Vt.FloatArray(s["creaseSharpness"]))
    if s["cornerSharpness"]:
        mesh.CreateCornerIndicesAttr(Vt.IntArray(s["corners"]))
        mesh.CreateCornerSharpnessesAttr(Vt.FloatArray(s["cornerSharpness"]))
    if s["holes"]:
        mesh.CreateHoleIndicesAttr(Vt.IntArray(s["holes"]))
    if s.get("uvs") is not None:
        pv = UsdGeom.PrimvarsAPI(mesh).CreatePrimvar("st", Sdf.ValueTypeNames.TexCoord2fArray, UsdGeom.Tokens.faceVarying)
        pv.Set(Vt.Vec2fArray([Gf.Vec2f(*t) for t in triples(s["uvs"], 2)]))
        pv.SetIndices(Vt.IntArray(s["uvIndices"]))
    return mesh


CUBE_POINTS = [(-0.5, -0.5, 0.5), (0.5, -0.5, 0.5), (-0.5, 0.5, 0.5), (0.5, 0.5, 0.5),
               (-0.5, 0.5, -0.5), (0.5, 0.5, -0.5), (-0.5, -0.5, -0.5), (0.5, -0.5, -0.5)]
CUBE_FACES = [0, 1, 3, 2, 2, 3, 5, 4, 4, 5, 7, 6, 6, 7, 1, 0, 1, 7, 5, 3, 6, 0, 2, 4]


def cube(stage, path):
    mesh = UsdGeom.Mesh.Define(stage, path)
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray([4] * 6))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray(CUBE_FACES))
    mesh.CreatePointsAttr(Vt.Vec3fArray([Gf.Vec3f(*p) for p in CUBE_POINTS]))
    return mesh


def features(outdir):
    stage = Usd.Stage.CreateInMemory()
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 0.25)
    stage.SetStartTimeCode(0)
    stage.SetEndTimeCode(10)
    world = UsdGeom.Xform.Define(stage, "/World")
    world.AddTranslateOp().Set(Gf.Vec3d(1, 2, 3))
    world.AddRotateXYZOp().Set(Gf.Vec3f(10, 20, 30))
    world.AddScaleOp().Set(Gf.Vec3f(1, 2, 0.5))

    body = cube(stage, "/World/Body")
    xf = UsdGeom.Xformable(body)
    t = xf.AddTranslateOp(opSuffix="offset")
    t.Set(Gf.Vec3d(0, 0, 0))
    t.Set(Gf.Vec3d(0, 0, 0), 0)
    t.Set(Gf.Vec3d(4, 0, -2), 10)
    xf.AddOrientOp().Set(Gf.Quatf(0.9238795, 0, 0.3826834, 0))
    pts = body.GetPointsAttr()
    pts.Set(Vt.Vec3fArray([Gf.Vec3f(*p) * 2 for p in CUBE_POINTS]), 0)
    pts.Set(Vt.Vec3fArray([Gf.Vec3f(p[0] * 3, p[1], p[2]) for p in CUBE_POINTS]), 10)
    body.CreateCreaseIndicesAttr(Vt.IntArray([0, 1, 3, 2, 0]))
    body.CreateCreaseLengthsAttr(Vt.IntArray([5]))
    body.CreateCreaseSharpnessesAttr(Vt.FloatArray([2.5]))

    arm = cube(stage, "/World/Arm")
    axf = UsdGeom.Xformable(arm)
    axf.AddTransformOp().Set(Gf.Matrix4d(1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 0, 0, 5, 6, 7, 1))
    axf.AddRotateZOp(UsdGeom.XformOp.PrecisionFloat, "spin").Set(45.0)
    # An inverted op: the attribute holds the value, xformOpOrder names it as !invert!.
    arm.GetPrim().CreateAttribute("xformOp:scale:flat", Sdf.ValueTypeNames.Float3).Set(Gf.Vec3f(2, 2, 4))
    axf.AddScaleOp(UsdGeom.XformOp.PrecisionFloat, "flat", True)
    arm.CreateCreaseIndicesAttr(Vt.IntArray([4, 5, 7, 6]))
    arm.CreateCreaseLengthsAttr(Vt.IntArray([4]))
    arm.CreateCreaseSharpnessesAttr(Vt.FloatArray([1, 2, 3]))
    arm.CreateCornerIndicesAttr(Vt.IntArray([0]))
    arm.CreateCornerSharpnessesAttr(Vt.FloatArray([4]))

    expected = {"upAxis": UsdGeom.GetStageUpAxis(stage), "metersPerUnit": UsdGeom.GetStageMetersPerUnit(stage), "times": {}}
    for label, time in (("default", Usd.TimeCode.Default()), ("0", 0), ("2.5", 2.5), ("10", 10)):
        meshes = {}
        for path in ("/World/Body", "/World/Arm"):
            prim = stage.GetPrimAtPath(path)
            m = UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(time)
            p = UsdGeom.Mesh(prim).GetPointsAttr().Get(time)
            if p is None:
                p = UsdGeom.Mesh(prim).GetPointsAttr().Get(0)
            meshes[path] = [c for q in p for c in m.Transform(Gf.Vec3d(q))]
        expected["times"][label] = meshes
    expected["creases"] = {"/World/Body": [[0, 1, 2.5], [1, 3, 2.5], [3, 2, 2.5], [2, 0, 2.5]],
                           "/World/Arm": [[4, 5, 1], [5, 7, 2], [7, 6, 3]]}
    stage.GetRootLayer().Export(f"{outdir}/features.usda")
    stage.GetRootLayer().Export(f"{outdir}/features.usdc")
    with open(f"{outdir}/features.json", "w") as f:
        json.dump(expected, f)


def main():
    shapes_file, outdir = sys.argv[1], sys.argv[2]
    with open(shapes_file) as f:
        shapes = json.load(f)["shapes"]
    for s in shapes:
        stage = Usd.Stage.CreateInMemory()
        UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
        UsdGeom.SetStageMetersPerUnit(stage, 1.0)
        author_shape(stage, "/Shape", s)
        stage.SetDefaultPrim(stage.GetPrimAtPath("/Shape"))
        stage.GetRootLayer().Export(f"{outdir}/{s['name']}.usda")
        stage.GetRootLayer().Export(f"{outdir}/{s['name']}.usdc")
    features(outdir)
    print(f"usd-core {'.'.join(map(str, Usd.GetVersion()))}: {len(shapes)} shapes and the features stage written to {outdir}")


if __name__ == "__main__":
    main()
