#!/usr/bin/env python3
"""Checks what the GUI exported, as a user would: OpenFOAM's checkMesh accepts
every exported polyMesh ("Mesh OK"), and with --finer PATCH the later export
has more boundary faces on PATCH than the first (the parameter edit took
effect). Exit status 0 when all hold; the reason on stderr otherwise."""
import argparse
import json
import os
import shutil
import subprocess
import sys


def fail(message):
    print("check_export: " + message, file=sys.stderr)
    sys.exit(1)


def check_mesh(case_dir):
    tool = shutil.which("checkMesh")
    if tool is None:
        fail("checkMesh not found (Debian package openfoam)")
    env = dict(os.environ, WM_PROJECT_DIR="/usr/share/openfoam")
    run = subprocess.run([tool, "-case", case_dir], env=env, capture_output=True, text=True)
    with open(os.path.join(case_dir, "checkMesh.log"), "w") as log:
        log.write(run.stdout + run.stderr)
    if "Mesh OK." not in run.stdout:
        tail = "\n".join(l for l in run.stdout.splitlines() if "***" in l or "Failed" in l)
        fail(f"checkMesh does not accept {case_dir}:\n{tail}")


def boundary_faces(case_dir, patch):
    with open(os.path.join(case_dir, "report.json")) as f:
        faces = json.load(f)["mesh"]["boundary_faces"]
    if patch not in faces:
        fail(f"{case_dir}/report.json has no patch {patch} (has {sorted(faces)})")
    return faces[patch]


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("exports", nargs="+", help="exported case folders, in order")
    ap.add_argument("--finer", metavar="PATCH", help="the last export has more faces on PATCH")
    args = ap.parse_args()
    for case_dir in args.exports:
        check_mesh(case_dir)
    if args.finer and len(args.exports) >= 2:
        first = boundary_faces(args.exports[0], args.finer)
        last = boundary_faces(args.exports[-1], args.finer)
        if not last > first:
            fail(f"{args.finer}: {last} boundary faces after the edit, {first} before")


if __name__ == "__main__":
    main()
