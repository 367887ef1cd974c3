#!/usr/bin/env python3
"""Runs the example sessions that export glTF and checks every file with the Khronos
validator (tests/gltf/validate.js): no error, no warning.

Usage: validate_examples.py SKETCHBONE NODE VALIDATOR_MODULES EXAMPLES_DIR SHARED_DATA
"""
import json
import os
import subprocess
import sys
import tempfile

sketchbone, node, modules, examples, shared = sys.argv[1:6]
here = os.path.dirname(os.path.abspath(__file__))
if not os.path.isdir(os.path.join(modules, "gltf-validator")):
    print(f"the Khronos glTF validator is not installed in {modules} "
          "(./run.sh test installs it with npm): skipped")
    sys.exit(77)
files = []
with tempfile.TemporaryDirectory() as tmp:
    for name in sorted(os.listdir(examples)):
        if not name.endswith(".json"):
            continue
        with open(os.path.join(examples, name)) as f:
            session = json.load(f)
        if not any("export_gltf" in step for step in session["steps"]):
            continue
        mesh = session["mesh"]
        if isinstance(mesh, str) and "shared/data" in mesh and not os.path.isdir(shared):
            print(f"{name}: ../shared/data is absent, not run")
            continue
        out = os.path.join(tmp, name[:-5])
        run = subprocess.run([sketchbone, "run", os.path.join(examples, name), "--out", out, "-q"])
        if run.returncode != 0:
            print(f"{name}: sketchbone run failed ({run.returncode})")
            sys.exit(1)
        files += [os.path.join(out, s["export_gltf"]) for s in session["steps"] if "export_gltf" in s]
    if not files:
        print("no example exports glTF")
        sys.exit(1)
    sys.exit(subprocess.run([node, os.path.join(here, "validate.js"), modules] + files).returncode)
