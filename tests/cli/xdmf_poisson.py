"""dolfinx reads ivmesh's XDMF; see xdmf_dolfinx.sh. argv: the coarse and the fine .xdmf of the cut
sphere (R 1.15 about (1, 1, 1), in the box [0, 2]^3 plus half a voxel of cap)."""
import sys

import numpy as np
import ufl
from dolfinx import fem, io
from dolfinx import mesh as dmesh
from dolfinx.fem.petsc import LinearProblem
from mpi4py import MPI

R, C = 1.15, np.array([1.0, 1.0, 1.0])


def read(path):
    with io.XDMFFile(MPI.COMM_WORLD, path, "r") as f:
        m = f.read_mesh(name="mesh")
        regions = f.read_meshtags(m, name="region")
        m.topology.create_connectivity(2, 3)
        tags = f.read_meshtags(m, name="tag")
    return m, regions, tags


def check_tags(m, regions, tags, h):
    ncells = m.topology.index_map(3).size_local
    assert regions.dim == 3 and len(regions.indices) == ncells and set(regions.values) == {1}, "cell tags"
    boundary = dmesh.exterior_facet_indices(m.topology)
    assert tags.dim == 2 and np.array_equal(np.sort(tags.indices), np.sort(boundary)), "every boundary facet, once"
    assert set(tags.values) == {1, 4}, set(tags.values)
    mid = dmesh.compute_midpoints(m, 2, tags.indices) - C
    on_sphere = np.abs(np.linalg.norm(mid, axis=1) - R)[tags.values == 1]
    on_cap = np.abs(np.abs(mid).max(axis=1) - (1 + h / 2))[tags.values == 4]
    assert on_sphere.max() < 0.5 * h and on_cap.max() < 1e-9, (on_sphere.max(), on_cap.max())


def poisson_error(m, tags):
    """-Δu = f with u = 1 + x² + 2y² + 3z²: u given on tag 1, its flux on tag 4; the L2 error of P1."""
    V = fem.FunctionSpace(m, ("Lagrange", 1))
    x = ufl.SpatialCoordinate(m)
    u_exact = 1 + x[0] ** 2 + 2 * x[1] ** 2 + 3 * x[2] ** 2
    u_d = fem.Function(V)
    u_d.interpolate(lambda X: 1 + X[0] ** 2 + 2 * X[1] ** 2 + 3 * X[2] ** 2)
    bc = fem.dirichletbc(u_d, fem.locate_dofs_topological(V, 2, tags.indices[tags.values == 1]))
    u, v = ufl.TrialFunction(V), ufl.TestFunction(V)
    ds = ufl.Measure("ds", domain=m, subdomain_data=tags)
    n = ufl.FacetNormal(m)
    a = ufl.inner(ufl.grad(u), ufl.grad(v)) * ufl.dx
    L = -ufl.div(ufl.grad(u_exact)) * v * ufl.dx + ufl.dot(ufl.grad(u_exact), n) * v * ds(4)
    uh = LinearProblem(a, L, bcs=[bc], petsc_options={"ksp_type": "preonly", "pc_type": "lu"}).solve()
    e2 = fem.assemble_scalar(fem.form((uh - u_exact) ** 2 * ufl.dx))
    return np.sqrt(m.comm.allreduce(e2, op=MPI.SUM))


errors = []
for path, n in zip(sys.argv[1:3], (13, 25)):
    m, regions, tags = read(path)
    h = 2 / (n - 1)
    check_tags(m, regions, tags, h)
    errors.append(poisson_error(m, tags))
    print(f"{path}: {m.topology.index_map(3).size_local} tets, {len(tags.indices)} boundary facets, L2 error {errors[-1]:.3e}")
rate = np.log2(errors[0] / errors[1])
print(f"L2 convergence rate {rate:.2f} (h halved)")
assert rate > 1.7, f"P1 Poisson L2 error falls at rate {rate:.2f}, expected about 2"
