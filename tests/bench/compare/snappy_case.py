"""The snappyHexMesh side of the comparison (issue 7): from the same domain
and the sizing UrbanVoro actually used, a blockMesh background and a
snappyHexMeshDict whose per-patch surface level gives faces of the same area
as UrbanVoro's refined surface triangles on that patch."""

import math
import os

HEADER = """FoamFile
{
    version     2.0;
    format      ascii;
    class       dictionary;
    object      %s;
}
"""


def read_obj_groups(path):
    """Vertices and, per `g` group, the triangles (fan-split polygons) of an OBJ."""
    verts, groups, current = [], {}, "default"
    with open(path) as f:
        for line in f:
            if line.startswith("v "):
                p = line.split()
                verts.append((float(p[1]), float(p[2]), float(p[3])))
            elif line.startswith("g ") or line.startswith("o "):
                current = line.split(None, 1)[1].strip() or "default"
            elif line.startswith("f "):
                idx = [int(t.split("/")[0]) for t in line.split()[1:]]
                idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
                for k in range(1, len(idx) - 1):
                    groups.setdefault(current, []).append((idx[0], idx[k], idx[k + 1]))
    return verts, groups


def tri_area(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    w = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    return 0.5 * math.sqrt(w[0] ** 2 + w[1] ** 2 + w[2] ** 2)


def mean_area_per_group(verts, groups):
    return {g: sum(tri_area(verts[a], verts[b], verts[c]) for a, b, c in tris) / len(tris)
            for g, tris in groups.items() if tris}


def bbox(verts):
    lo = [min(v[i] for v in verts) for i in range(3)]
    hi = [max(v[i] for v in verts) for i in range(3)]
    return lo, hi


def plan(verts, groups, refined_mean_area, background, patch_types):
    """Background cell size, box, per-patch levels and a point in the fluid.

    `background` is UrbanVoro's interior lattice spacing; a patch's level L
    makes snappy's surface faces (background / 2^L)^2 as large as UrbanVoro's
    mean refined triangle on that patch."""
    lo, hi = bbox(verts)
    # A margin of an odd fraction of a cell keeps the domain's own planar
    # sides off the background's faces (snappy snaps to them instead).
    margin = 0.37 * background
    blo = [lo[i] - margin for i in range(3)]
    n = [max(1, int(math.ceil((hi[i] - lo[i] + 2 * margin) / background))) for i in range(3)]
    bhi = [blo[i] + n[i] * background for i in range(3)]
    levels = {}
    for g, a in refined_mean_area.items():
        side = math.sqrt(max(a, 1e-300))
        levels[g] = max(0, int(round(math.log2(background / side))))
    # A point in the fluid: above the domain's centre, under its top, off
    # every background face and cell centre.
    location = [lo[0] + 0.5123 * (hi[0] - lo[0]), lo[1] + 0.4871 * (hi[1] - lo[1]),
                lo[2] + 0.9137 * (hi[2] - lo[2])]
    return {"box": (blo, bhi), "divisions": n, "levels": levels, "location": location,
            "background": background, "patch_types": patch_types}


def block_mesh_dict(p):
    (lo, hi), n = p["box"], p["divisions"]
    pts = [(lo[0], lo[1], lo[2]), (hi[0], lo[1], lo[2]), (hi[0], hi[1], lo[2]),
           (lo[0], hi[1], lo[2]), (lo[0], lo[1], hi[2]), (hi[0], lo[1], hi[2]),
           (hi[0], hi[1], hi[2]), (lo[0], hi[1], hi[2])]
    s = HEADER % "blockMeshDict"
    s += "scale 1;\nvertices\n(\n"
    s += "".join("    (%.10g %.10g %.10g)\n" % q for q in pts)
    s += ");\nblocks\n(\n    hex (0 1 2 3 4 5 6 7) (%d %d %d) simpleGrading (1 1 1)\n);\n" % tuple(n)
    s += "edges ();\nboundary\n(\n    background\n    {\n        type patch;\n"
    s += "        faces ((0 3 2 1) (4 5 6 7) (0 1 5 4) (2 3 7 6) (0 4 7 3) (1 2 6 5));\n"
    s += "    }\n);\nmergePatchPairs ();\n"
    return s


def surface_feature_extract_dict(included_angle):
    s = HEADER % "surfaceFeatureExtractDict"
    s += """domain.obj
{
    extractionMethod    extractFromSurface;
    includedAngle       %g;
    writeObj            no;
}
""" % included_angle
    return s


def snappy_dict(p, feature_level):
    levels = p["levels"]
    lmin, lmax = min(levels.values()), max(levels.values())
    regions = ""
    for g in sorted(levels):
        regions += "                %s { level (%d %d); patchInfo { type %s; } }\n" % (
            g, levels[g], levels[g], p["patch_types"].get(g, "patch"))
    s = HEADER % "snappyHexMeshDict"
    s += """castellatedMesh true;
snap            true;
addLayers       false;
geometry
{
    domain.obj { type triSurfaceMesh; name domain; }
}
castellatedMeshControls
{
    maxLocalCells       10000000;
    maxGlobalCells      50000000;
    minRefinementCells  0;
    maxLoadUnbalance    0.10;
    nCellsBetweenLevels 3;
    features ( { file "domain.eMesh"; level %d; } );
    refinementSurfaces
    {
        domain
        {
            level (%d %d);
            regions
            {
%s            }
        }
    }
    resolveFeatureAngle 30;
    refinementRegions { }
    locationInMesh (%.10g %.10g %.10g);
    allowFreeStandingZoneFaces true;
}
snapControls
{
    nSmoothPatch            3;
    tolerance               2.0;
    nSolveIter              30;
    nRelaxIter              5;
    nFeatureSnapIter        10;
    implicitFeatureSnap     false;
    explicitFeatureSnap     true;
    multiRegionFeatureSnap  true;
}
addLayersControls
{
    relativeSizes               true;
    layers                      { }
    expansionRatio              1.0;
    finalLayerThickness         0.3;
    minThickness                0.1;
    nGrow                       0;
    featureAngle                60;
    nRelaxIter                  3;
    nSmoothSurfaceNormals       1;
    nSmoothNormals              3;
    nSmoothThickness            10;
    maxFaceThicknessRatio       0.5;
    maxThicknessToMedialRatio   0.3;
    minMedialAxisAngle          90;
    nBufferCellsNoExtrude       0;
    nLayerIter                  50;
}
meshQualityControls
{
    #includeEtc "caseDicts/meshQualityDict"
    nSmoothScale    4;
    errorReduction  0.75;
}
mergeTolerance 1e-6;
""" % (feature_level, lmin, lmax, regions, p["location"][0], p["location"][1],
       p["location"][2])
    return s


SYSTEM_FILES = {
    "controlDict": """application     snappyHexMesh;
startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         1;
deltaT          1;
writeControl    timeStep;
writeInterval   1;
writeFormat     ascii;
writePrecision  12;
runTimeModifiable false;
""",
    "fvSchemes": """ddtSchemes { default steadyState; }
gradSchemes { default Gauss linear; }
divSchemes { default none; }
laplacianSchemes { default Gauss linear corrected; }
interpolationSchemes { default linear; }
snGradSchemes { default corrected; }
""",
    "fvSolution": "",
}


def write_case(case_dir, obj_path, p, sharp_angle_deg=30.0):
    """The snappy case folder; returns the dictionaries the user had to write."""
    os.makedirs(os.path.join(case_dir, "system"), exist_ok=True)
    tri = os.path.join(case_dir, "constant", "triSurface")
    os.makedirs(tri, exist_ok=True)
    dst = os.path.join(tri, "domain.obj")
    if os.path.lexists(dst):
        os.remove(dst)
    os.symlink(os.path.abspath(obj_path), dst)
    # A feature level as fine as the finest patch: patch outlines and
    # building edges are what snappy must keep.
    dicts = {
        "blockMeshDict": block_mesh_dict(p),
        "surfaceFeatureExtractDict": surface_feature_extract_dict(180.0 - sharp_angle_deg),
        "snappyHexMeshDict": snappy_dict(p, max(p["levels"].values())),
    }
    for name, body in SYSTEM_FILES.items():
        dicts[name] = HEADER % name + body
    for name, body in dicts.items():
        with open(os.path.join(case_dir, "system", name), "w") as f:
            f.write(body)
    return {k: dicts[k] for k in ("blockMeshDict", "surfaceFeatureExtractDict",
                                  "snappyHexMeshDict")}
