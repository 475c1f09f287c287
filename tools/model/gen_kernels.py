"""Derive the models symbolically and write the C kernels into generated/.

    PYTHONHASHSEED=0 python3 tools/model/gen_kernels.py --out generated --doc docs/scenario.md

Writes the kernels (PREFIX_kernels.{c,h,txt}), the models' metadata (PREFIX_meta.{c,h},
wmr_gen_meta.h), the robot's frame tree (wmr_robot_tree.h) and the parameter tables of
docs/scenario.md (between its marker comments; --doc-out writes the page elsewhere). Run through 'make regen'; 'make check-generated' regenerates into build/
and diffs.
"""

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import sympy as sp  # noqa: E402

import codegen  # noqa: E402
import model_robot  # noqa: E402
import model_wheel  # noqa: E402

PINNED_SYMPY = "1.14.0"


def main():
    ap = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    ap.add_argument("--out", required=True, help="output directory")
    ap.add_argument("--doc", help="the Markdown page with the parameter tables' markers (docs/scenario.md)")
    ap.add_argument("--doc-out", help="where to write that page (default: over --doc)")
    args = ap.parse_args()
    if sp.__version__ != PINNED_SYMPY:
        sys.exit("gen_kernels: SymPy %s found, %s pinned (tools/requirements.txt)" % (sp.__version__, PINNED_SYMPY))
    os.makedirs(args.out, exist_ok=True)
    codegen.emit_meta_types(args.out)
    doc = open(args.doc).read() if args.doc else None
    for name, mod in (("wheel", model_wheel), ("robot", model_robot)):
        meta = mod.model()
        if doc is not None:
            doc = codegen.splice_doc(doc, "%s parameters" % name, name, codegen.param_table(meta, name))
    t0 = time.time()
    kernels, inputs, arrays = model_wheel.build()
    codegen.emit_meta("wmr_wheel", model_wheel.model(), kernels, args.out)
    ops = codegen.emit("wmr_wheel", "Single torus wheel (paper section 2)", kernels, inputs, arrays, args.out)
    print("gen_kernels: wheel: %d kernels, %d operations, %.1f s" % (len(kernels), sum(ops.values()), time.time() - t0),
          file=sys.stderr)
    t0 = time.time()
    kernels, inputs, arrays = model_robot.build()
    codegen.emit_meta("wmr_robot", model_robot.model(), kernels, args.out)
    codegen.emit_tree("wmr_robot", model_robot.model(), model_robot.tree(), args.out)
    ops = codegen.emit("wmr_robot", "Three-wheeled robot, platform side (paper sections 3-4)", kernels, inputs, arrays, args.out)
    print("gen_kernels: robot: %d kernels, %d operations, %.1f s" % (len(kernels), sum(ops.values()), time.time() - t0),
          file=sys.stderr)
    if doc is not None:
        with open(args.doc_out or args.doc, "w") as fh:
            fh.write(doc)


if __name__ == "__main__":
    main()
