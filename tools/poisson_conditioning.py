#!/usr/bin/python3
"""Is a mesh solver-ready? Poisson (-Δu = 1, u = 0 on the facets of tag 1) on each ivmesh XDMF file
given, with P1 elements in FEniCSx (Debian python3-dolfinx), solved by conjugate gradients twice:
unpreconditioned and Jacobi-preconditioned, to a relative residual of 1e-8. For each it prints the
CG iterations and the condition number estimated from the Lanczos values CG computes on the way
(PETSc's KSPComputeExtremeSingularValues), so a raw and an improved mesh of the same volume can be
compared: slivers raise the condition number and with it the iterations.

    ivmesh mesh VOLUME --iso A --no-improve --out raw.xdmf
    ivmesh mesh VOLUME --iso A --out improved.xdmf
    /usr/bin/python3 tools/poisson_conditioning.py raw.xdmf improved.xdmf [--json out.json]

Not part of the test suite (it takes about a minute on a CT head); issue 18 asks for its figures.
"""
import argparse
import json
import sys
import time

import numpy as np
import ufl
from dolfinx import fem, io
from dolfinx.fem.petsc import assemble_matrix, assemble_vector, apply_lifting, set_bc
from mpi4py import MPI
from petsc4py import PETSc


def read(path):
    with io.XDMFFile(MPI.COMM_WORLD, path, "r") as f:
        m = f.read_mesh(name="mesh")
        m.topology.create_connectivity(2, 3)
        tags = f.read_meshtags(m, name="tag")
    return m, tags


def system(m, tags, dirichlet_tag):
    V = fem.FunctionSpace(m, ("Lagrange", 1))
    facets = tags.indices[tags.values == dirichlet_tag]
    if len(facets) == 0:
        raise SystemExit(f"no boundary facet carries tag {dirichlet_tag}")
    zero = fem.Constant(m, PETSc.ScalarType(0))
    bc = fem.dirichletbc(zero, fem.locate_dofs_topological(V, 2, facets), V)
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
    a = fem.form(ufl.inner(ufl.grad(u), ufl.grad(v)) * ufl.dx)
    L = fem.form(fem.Constant(m, PETSc.ScalarType(1)) * v * ufl.dx)
    A = assemble_matrix(a, bcs=[bc])
    A.assemble()
    b = assemble_vector(L)
    apply_lifting(b, [a], bcs=[[bc]])
    b.ghostUpdate(addv=PETSc.InsertMode.ADD, mode=PETSc.ScatterMode.REVERSE)
    set_bc(b, [bc])
    return V, A, b


def cg(A, b, pc, max_it):
    ksp = PETSc.KSP().create(MPI.COMM_WORLD)
    ksp.setOperators(A)
    ksp.setType("cg")
    ksp.getPC().setType(pc)
    ksp.setTolerances(rtol=1e-8, max_it=max_it)
    ksp.setComputeSingularValues(True)
    x = b.duplicate()
    t0 = time.perf_counter()
    ksp.solve(b, x)
    secs = time.perf_counter() - t0
    smax, smin = ksp.computeExtremeSingularValues()
    return {"iterations": ksp.getIterationNumber(), "converged": ksp.getConvergedReason() > 0,
            "condition_estimate": smax / smin if smin > 0 else float("inf"), "seconds": secs}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("meshes", nargs="+", help="ivmesh .xdmf files (the .h5 beside each)")
    ap.add_argument("--dirichlet-tag", type=int, default=1, help="boundary tag held at u = 0 (default 1)")
    ap.add_argument("--max-it", type=int, default=50000)
    ap.add_argument("--json", help="also write the figures here")
    args = ap.parse_args()
    out = []
    for path in args.meshes:
        m, tags = read(path)
        V, A, b = system(m, tags, args.dirichlet_tag)
        row = {"mesh": path, "tets": m.topology.index_map(3).size_local, "dofs": V.dofmap.index_map.size_local}
        for pc in ("none", "jacobi"):
            row[pc] = cg(A, b, pc, args.max_it)
        out.append(row)
        print(f"{path}: {row['tets']} tets, {row['dofs']} dofs; CG iterations / condition estimate: "
              f"unpreconditioned {row['none']['iterations']} / {row['none']['condition_estimate']:.3g}, "
              f"Jacobi {row['jacobi']['iterations']} / {row['jacobi']['condition_estimate']:.3g}"
              + ("" if row["none"]["converged"] and row["jacobi"]["converged"] else "  (NOT CONVERGED)"))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)
    return 0 if all(r["none"]["converged"] and r["jacobi"]["converged"] for r in out) else 1


if __name__ == "__main__":
    sys.exit(main())
