import os
import signal
import subprocess
import sys

import numpy as np
import pointillist as pt
import pytest

# A shell's background job starts with SIGINT ignored, and an ignored signal is
# inherited by every subprocess: restore Python's handler, so the interrupt tests'
# children (which get Ctrl-C) see it wherever the suite was started from.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

_DATA = __import__("pathlib").Path(__file__).resolve().parent / "data"

#: One valid instance factory per public sampler (rng given where randomised),
#: with a valid n for whole-set samplers that constrain it.
FACTORIES = {
    "white_noise": (lambda rng: pt.WhiteNoise(3, rng=rng), 100),
    "grid": (lambda rng: pt.Grid(2, rng=rng), 64),
    "stratified": (lambda rng: pt.Stratified(2, rng=rng), 64),
    "latin_hypercube": (lambda rng: pt.LatinHypercube(3, rng=rng), 100),
    "orthogonal_array": (lambda rng: pt.OrthogonalArray(4, rng=rng), 49),
    "van_der_corput": (lambda rng: pt.VanDerCorput(3, scramble="owen", rng=rng), 100),
    "hammersley": (lambda rng: pt.Hammersley(3, scramble="owen", rng=rng), 128),
    "cascaded_sobol": (lambda rng: pt.CascadedSobol(4, rng=rng), 128),
    "halton": (lambda rng: pt.Halton(5, rng=rng), 100),
    "faure": (lambda rng: pt.Faure(3, rng=rng), 81),
    "sobol": (lambda rng: pt.Sobol(4, rng=rng), 128),
    "niederreiter": (lambda rng: pt.Niederreiter(4, rng=rng), 128),
    "digital_net_b2": (
        lambda rng: pt.DigitalNetB2(np.stack([np.eye(8, dtype=np.uint8), np.eye(8, dtype=np.uint8)[::-1]]), rng=rng),
        256,
    ),
    "digital_net": (
        lambda rng: pt.DigitalNet(
            3, np.stack([np.eye(4, dtype=np.uint32), np.triu(np.ones((4, 4), dtype=np.uint32))]), rng=rng
        ),
        81,
    ),
    "owen_optimized": (lambda rng: pt.OwenOptimized(str(_DATA / "owen_tree_tiny.json"), scramble="tail", rng=rng), 32),
    "rank1_lattice": (lambda rng: pt.Rank1Lattice(3, korobov=7, randomize="rotation", rng=rng), 101),
    "fibonacci": (lambda rng: pt.Fibonacci(randomize="rotation", rng=rng), 89),
    "kronecker": (lambda rng: pt.Kronecker(3, randomize="rotation", rng=rng), 100),
    "multi_jittered": (lambda rng: pt.MultiJittered(rng=rng), 96),
    "correlated_multi_jittered": (lambda rng: pt.CorrelatedMultiJittered(rng=rng), 96),
    "pmj02": (lambda rng: pt.Pmj02(rng=rng), 100),
    "pmj02bn": (lambda rng: pt.Pmj02bn(rng=rng), 100),
    "sample_elimination": (lambda rng: pt.SampleElimination(2, toroidal=True, rng=rng), 100),
    "forced_random": (lambda rng: pt.ForcedRandom(rng=rng), 100),
    "ldbn": (lambda rng: pt.Ldbn(randomize="shift", rng=rng), 256),
    "lloyd": (lambda rng: pt.Lloyd(iterations=500, tolerance=0.05, rng=rng), 100),
    "gaussian_blue_noise": (lambda rng: pt.GaussianBlueNoise(iterations=30, rng=rng), 100),
    "step_blue_noise": (lambda rng: pt.StepBlueNoise(rng=rng), 100),
    "fattal": (lambda rng: pt.Fattal(sweeps=10, rng=rng), 100),
    "ccvt": (lambda rng: pt.Ccvt(capacity=32, rng=rng), 100),
    "bnot": (lambda rng: pt.Bnot(iterations=5, rng=rng), 100),
    "fpo": (lambda rng: pt.Fpo(rng=rng), 100),
    "sot": (lambda rng: pt.SlicedOT(3, iterations=20, slices=8, rng=rng), 100),
    "cube_sot": (lambda rng: pt.CubeSOT(2, iterations=20, slices=8, projections=[((0,), 2)], rng=rng), 100),
    "sphere_sot": (lambda rng: pt.SphereSOT(3, iterations=20, slices=8, rng=rng), 100),
    "projective_sot": (lambda rng: pt.ProjectiveSOT(iterations=20, slices=8, rng=rng), 100),
    "hyperbolic_sot": (lambda rng: pt.HyperbolicSOT(2, iterations=20, slices=8, rng=rng), 100),
    "sample_lloyd": (lambda rng: pt.SampleLloyd(3, iterations=5, probes_per_point=8, rng=rng), 100),
    "poisson_disk": (lambda rng: pt.PoissonDisk(2, rho=0.7, toroidal=True, rng=rng), 100),
    # Issue 15: spherical baselines and mesh samplers (a small generated icosphere, no files).
    "sphere_poisson_disk": (lambda rng: pt.SpherePoissonDisk(rng=rng), 100),
    "sphere_stratified": (lambda rng: pt.SphereStratified(rng=rng), 100),
    "sphere_lloyd": (lambda rng: pt.SphereLloyd(iterations=5, rng=rng), 100),
    "mesh_uniform": (lambda rng: pt.MeshUniform(pt.mesh.icosphere(1), rng=rng), 100),
    "mesh_elimination": (lambda rng: pt.MeshElimination(pt.mesh.icosphere(1), rng=rng), 100),
    "mesh_poisson_disk": (lambda rng: pt.MeshPoissonDisk(pt.mesh.icosphere(1), rng=rng), 100),
    "mesh_sot": (lambda rng: pt.MeshSOT(pt.mesh.icosphere(1), iterations=20, slices=8, rng=rng), 100),
}


@pytest.fixture(params=sorted(FACTORIES))
def sampler_case(request):
    make, n = FACTORIES[request.param]
    return request.param, make, n


def outputs_on_thread_counts(code: str, threads: "tuple[int, ...]" = (1, 3)) -> "list[str]":
    """The stripped stdout of ``python -c code`` under each ``RAYON_NUM_THREADS``."""
    out = []
    for t in threads:
        env = dict(os.environ, RAYON_NUM_THREADS=str(t))
        r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
        out.append(r.stdout.strip())
    return out
