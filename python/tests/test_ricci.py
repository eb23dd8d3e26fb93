"""The Python module against the CLI and against mathematics: same reports as `ricci map`,
shapes and dtypes refused with ValueError, library errors as matching exception classes."""
import json
import math
import os
import subprocess
import tempfile

import numpy as np
import pytest

import ricci

DATA = os.environ.get("RICCI_TEST_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "tests", "data"))
SHARED = os.environ.get("RICCI_SHARED_MESHES", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared", "meshes"))
CLI = os.environ.get("RICCI_CLI", "ricci")


def cli_report(path, *args):
    with tempfile.TemporaryDirectory() as d:
        report = os.path.join(d, "r.json")
        subprocess.run([CLI, "map", path, "--report", report, "--quiet", *args], check=False)
        with open(report) as f:
            return json.load(f)


def shared(name):
    path = os.path.join(SHARED, name)
    if not os.path.exists(path):
        pytest.skip(f"../shared/meshes/{name} not found: skipping real-mesh test")
    return path


def test_read_mesh_shapes_and_info():
    V, F = ricci.read_mesh(os.path.join(DATA, "cat_head.obj"))
    assert V.shape == (131, 3) and V.dtype == np.float64
    assert F.shape == (248, 3) and F.dtype == np.int64
    i = ricci.info(V, F)
    assert (i["genus"], i["boundaries"], i["components"]) == (0, 1, 1)
    assert i["euler"] == 131 - i["edges"] + 248 == 1


@pytest.mark.parametrize("name,key", [("cat_head.obj", None), ("torus.obj", "tau_reduced"),
                                      ("double-torus.obj", "systole")])
def test_python_equals_cli(name, key):
    path = os.path.join(DATA, name)
    V, F = ricci.read_mesh(path)
    m = ricci.conformal_map(V, F)
    r = cli_report(path)
    assert m["status"] == r["status"] == "converged"
    assert m["report"]["target"] == r["target"]
    assert m["report"]["distortion"]["qc_mean"] == pytest.approx(r["distortion"]["qc_mean"], abs=1e-12)
    if key:
        a, b = np.asarray(m["report"][key], float), np.asarray(r[key], float)
        assert np.allclose(a, b, rtol=0, atol=1e-12)
    assert m["corner_uv"].shape == (3 * len(F), 2)
    assert np.all(np.isfinite(m["corner_uv"]))


def test_annulus_modulus_equals_cli_and_is_invariant_under_scaling():
    path = shared("annulus.obj")
    V, F = ricci.read_mesh(path)
    m = ricci.conformal_map(V, F, to="annulus")
    r = cli_report(path, "--to", "annulus")
    assert m["report"]["modulus"] == pytest.approx(r["modulus"], abs=1e-12)
    assert m["report"]["modulus"] == pytest.approx(math.log(1 / m["report"]["inner_radius"]) / (2 * math.pi), abs=1e-12)
    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    moved = ricci.conformal_map(3.7 * V @ rot.T + 1.5, F, to="annulus")
    assert moved["report"]["modulus"] == pytest.approx(m["report"]["modulus"], rel=1e-9)


def test_disk_map_lies_in_the_unit_disk_with_the_boundary_on_the_circle():
    V, F = ricci.read_mesh(os.path.join(DATA, "hemisphere.obj"))
    m = ricci.conformal_map(V, F, to="disk")
    uv = m["vertex_uv"]
    assert np.all(np.hypot(uv[:, 0], uv[:, 1]) <= 1 + 1e-9)
    assert m["report"]["distortion"]["flipped_faces"] == 0
    assert m["face_qc"].shape == (len(F),) and np.all(m["face_qc"] >= 1 - 1e-12)


def test_sphere_methods_agree_up_to_rotation_and_equal_the_cli():
    path = os.path.join(DATA, "spot_lowres.obj")
    V, F = ricci.read_mesh(path)
    a = ricci.conformal_map(V, F, to="sphere")
    b = ricci.conformal_map(V, F, to="sphere", sphere_method="spherical")
    assert a["report"]["sphere_method"] == "punctured_plane"
    assert b["report"]["sphere_method"] == "spherical_flow"
    assert cli_report(path, "--sphere-method", "spherical")["sphere_method"] == "spherical_flow"
    Sa, Sb = a["domain"][0], b["domain"][0]
    # The best rotation taking one image to the other (orthogonal Procrustes) leaves rounding.
    U, _, Wt = np.linalg.svd(Sb.T @ Sa)
    R = U @ Wt
    assert np.linalg.det(R) > 0  # a rotation, not a reflection
    assert np.abs(Sa @ R.T - Sb).max() < 1e-7
    with pytest.raises(ValueError):
        ricci.conformal_map(V, F, to="sphere", sphere_method="stereographic")


def test_flow_reaches_the_target_and_gauss_bonnet():
    V, F = ricci.read_mesh(os.path.join(DATA, "spot_lowres.obj"))
    f = ricci.flow(V, F, target="uniform")
    assert f["status"] == "converged"
    assert np.max(np.abs(f["curvature"] - f["target_curvature"])) <= 1e-10
    assert abs(f["curvature"].sum() - 4 * math.pi) <= 1e-9  # chi = 2
    # Inexact Newton: a factorization or two, Krylov iterations for the other steps, in double.
    assert 1 <= f["factorizations"] < f["newton_iterations"]
    assert f["cg_iterations"] > 0 and f["precision"] == "double"
    # An explicit target: twice as much curvature at vertex 0, compensated at vertex 1.
    k = np.full(len(V), 4 * math.pi / len(V))
    k[0] *= 2
    k[1] = 0
    g = ricci.flow(V, F, target=k)
    assert g["status"] == "converged" and abs(g["curvature"][0] - k[0]) <= 1e-10


def test_bad_shapes_and_dtypes_are_value_errors():
    V, F = ricci.read_mesh(os.path.join(DATA, "cat_head.obj"))
    with pytest.raises(ValueError, match=r"V must have shape \(n, 3\)"):
        ricci.conformal_map(V[:, :2], F)
    with pytest.raises(ValueError, match="integer vertex indices"):
        ricci.conformal_map(V, F.astype(float))
    with pytest.raises(ValueError, match="outside"):
        bad = F.copy()
        bad[5, 1] = 1000
        ricci.info(V, bad)
    with pytest.raises(TypeError, match="unknown option"):
        ricci.conformal_map(V, F, centre=3)
    with pytest.raises(ValueError, match="target must be"):
        ricci.flow(V, F, target="round")
    with pytest.raises(ValueError, match="copies"):
        ricci.conformal_map(V, F, copies=1000)
    with pytest.raises(ValueError, match="disk_method"):
        ricci.conformal_map(V, F, disk_method="bogus")


def test_library_errors_are_python_exceptions_of_matching_classes():
    with pytest.raises(ricci.IOError):
        ricci.read_mesh("/nonexistent/mesh.obj")
    assert issubclass(ricci.IOError, OSError) and issubclass(ricci.InvalidInput, ValueError)
    for cls in (ricci.InvalidInput, ricci.TopologyError, ricci.IOError, ricci.FormatError):
        assert issubclass(cls, ricci.Error)
    V, F = ricci.read_mesh(os.path.join(DATA, "moebius.obj"))
    with pytest.raises(ricci.InvalidInput, match="orient"):
        ricci.conformal_map(V, F)
    V, F = ricci.read_mesh(os.path.join(DATA, "torus.obj"))
    with pytest.raises(ricci.TopologyError):
        ricci.conformal_map(V, F, to="disk")
    V[0, 0] = float("nan")
    with pytest.raises(ricci.InvalidInput):
        ricci.conformal_map(V, F)


def test_write_mesh_round_trips_with_texture_coordinates(tmp_path):
    V, F = ricci.read_mesh(os.path.join(DATA, "cat_head.obj"))
    m = ricci.conformal_map(V, F, to="disk")
    out = tmp_path / "uv.obj"
    ricci.write_mesh(str(out), V, F, m["corner_uv"])
    V2, F2 = ricci.read_mesh(str(out))
    assert np.array_equal(F, F2) and np.allclose(V, V2, atol=0)
    assert sum(1 for line in open(out) if line.startswith("vt ")) == len(V)  # no seams in a disk
    with pytest.raises(ValueError, match="3 per face"):
        ricci.write_mesh(str(out), V, F, m["corner_uv"][:10])


def test_flow_solver_warm_starts_repeated_solves():
    V, F = ricci.read_mesh(os.path.join(DATA, "spot_lowres.obj"))
    solver = ricci.FlowSolver(V, F)
    assert solver.num_vertices == len(V)
    k = np.full(len(V), 4 * math.pi / len(V))
    first = solver.solve(k)
    assert first["status"] == "converged"
    k2 = k.copy()
    k2[0] *= 1.05
    k2[1] -= 0.05 * k[0]  # same total: Gauss-Bonnet
    cold = ricci.flow(V, F, target=k2)
    warm = solver.solve(k2)
    assert warm["status"] == cold["status"] == "converged"
    assert np.allclose(warm["curvature"], cold["curvature"], atol=1e-9)
    assert warm["newton_iterations"] < cold["newton_iterations"]


def test_progress_reaches_python_with_the_phase():
    V, F = ricci.read_mesh(os.path.join(DATA, "double-torus.obj"))
    seen = []
    m = ricci.conformal_map(V, F, progress=seen.append)
    assert m["status"] == "converged"
    assert len(seen) == m["report"]["newton_iterations"]
    assert seen[0]["phase"] == "H2, exact, no flips" and seen[0]["step"] == 1
    assert seen[-1]["max_error"] < seen[0]["max_error"]
    with pytest.raises(TypeError, match="callable"):
        ricci.conformal_map(V, F, progress=3)
    steps = []
    f = ricci.flow(V, F, target="uniform", progress=steps.append)
    assert len(steps) == f["newton_iterations"] > 0
