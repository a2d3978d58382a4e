"""Sampling triangle meshes: uniform, blue noise, intrinsic sliced OT (issue 15).

:class:`Mesh` holds validated vertices and triangles (the core refuses empty
meshes, NaN or infinite vertices, indices out of range and zero-area
triangles); :func:`load` reads OBJ, PLY, OFF and STL through trimesh (or
meshio), the optional extra ``pointillist[mesh]``.

Samplers on the ``mesh`` domain (``pointillist sample mesh_sot --mesh bunny.obj
-n 4096 -o pts.ply``): :class:`MeshUniform` (any unit-cube sampler warped by
the inverse area CDF and Heitz's square-to-triangle map), :class:`MeshElimination`
(Yuksel's sample elimination), :class:`MeshPoissonDisk` (dart throwing over
uniform candidates), both with Euclidean or geodesic distance, and
:class:`MeshSOT` (conformal map to S², NESOTS there with the pulled-back area
density, and back). :meth:`~MeshUniform.sample_on_mesh` also returns the
triangle, barycentric coordinates and normal of every point.

>>> import pointillist as pt
>>> m = pt.mesh.icosphere(2)
>>> s = pt.mesh.MeshUniform(m, rng=1).sample_on_mesh(4)
>>> s.points.shape, s.triangles.shape, s.barycentric.shape
((4, 3), (4,), (4, 3))
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
from typing import Any, Callable, ClassVar, Dict, List, Literal, NamedTuple, Optional, Tuple, Union

import numpy as np

from pointillist import _core
from pointillist._rng import RngLike
from pointillist.errors import ParameterError
from pointillist.sampler import IterativeSampler, Report, Sampler, _as_int

__all__ = [
    "Mesh",
    "MeshPoints",
    "ConformalMap",
    "load",
    "icosphere",
    "torus",
    "conformal_map",
    "write_ply",
    "MeshUniform",
    "MeshElimination",
    "MeshPoissonDisk",
    "MeshSOT",
    "MeshSOTReport",
    "HeatGeodesics",
    "geodesic_distance",
    "heat_pair_distances",
]

_EXTRA = "install pointillist[mesh] (trimesh and scipy) to {}"


class Mesh:
    """A validated triangle mesh: ``vertices`` (V, 3) float64, ``faces`` (F, 3) int64.

    ``areas`` (F,), unit ``normals`` (F, 3) and ``total_area`` are computed by
    the core, which refuses an empty mesh, NaN or infinite vertices, indices out
    of range and degenerate (zero-area) triangles with a
    :class:`~pointillist.ParameterError` naming the first one. Non-manifold edges
    are refused only where they matter (geodesic distances, the conformal map);
    :meth:`topology` reports them.
    """

    vertices: np.ndarray
    faces: np.ndarray
    areas: np.ndarray
    normals: np.ndarray
    total_area: float

    def __init__(self, vertices: Any, faces: Any) -> None:
        v = np.ascontiguousarray(np.asarray(vertices, dtype=np.float64))
        f_in = np.asarray(faces)
        if f_in.size and not np.issubdtype(f_in.dtype, np.integer):
            if not np.all(np.equal(np.mod(f_in, 1), 0)):
                raise ParameterError("invalid mesh: faces must be integer vertex indices")
        f = np.ascontiguousarray(f_in.astype(np.int64)) if f_in.size else np.zeros((0, 3), np.int64)
        if v.ndim != 2 or (v.size and v.shape[1] != 3) or f.ndim != 2 or (f.size and f.shape[1] != 3):
            raise ParameterError(f"invalid mesh: vertices must be (V, 3) and faces (F, 3), got {v.shape} and {f.shape}")
        v, f = v.reshape(-1, 3), f.reshape(-1, 3)
        areas, normals, total = _core.mesh_check(v, f)
        v.setflags(write=False)
        f.setflags(write=False)
        object.__setattr__(self, "vertices", v)
        object.__setattr__(self, "faces", f)
        object.__setattr__(self, "areas", areas)
        object.__setattr__(self, "normals", normals)
        object.__setattr__(self, "total_area", float(total))
        object.__setattr__(self, "_cache", {})

    def __setattr__(self, key: str, value: Any) -> None:
        raise AttributeError("Mesh is immutable; build a new one")

    def __repr__(self) -> str:
        with np.printoptions(threshold=sys.maxsize, floatmode="unique"):
            return f"mesh.Mesh(vertices={np.array_repr(self.vertices)}, faces={np.array_repr(self.faces)})"

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, Mesh)
            and np.array_equal(self.vertices, other.vertices)
            and np.array_equal(self.faces, other.faces)
        )

    def __hash__(self) -> int:
        return hash((self.vertices.tobytes(), self.faces.tobytes()))

    @property
    def bbox_diagonal(self) -> float:
        """Length of the bounding-box diagonal."""
        return float(np.linalg.norm(self.vertices.max(axis=0) - self.vertices.min(axis=0)))

    def topology(self) -> Dict[str, int]:
        """Edge counts, boundary/non-manifold/misoriented edges, components, Euler characteristic."""
        return dict(_core.mesh_topology(self.vertices, self.faces))

    def genus(self) -> float:
        """The genus of a closed, connected surface from χ = 2 − 2g."""
        return (2 - self.topology()["euler_characteristic"]) / 2

    def distance(self, points: Any) -> float:
        """The largest distance from ``points`` (n, 3) to the surface (an O(n·F) scan)."""
        return float(_core.mesh_max_distance(self.vertices, self.faces, _points3(points)))

    def vertex_areas(self) -> np.ndarray:
        """A third of the area of each vertex's triangles (the lumped mass)."""
        out = np.zeros(len(self.vertices))
        np.add.at(out, self.faces.ravel(), np.repeat(self.areas / 3.0, 3))
        return out


def _points3(points: Any) -> np.ndarray:
    p = np.ascontiguousarray(np.asarray(points, dtype=np.float64))
    if p.ndim != 2 or p.shape[1] != 3:
        raise ParameterError(f"invalid points: need an (n, 3) array, got shape {p.shape}")
    return p


class MeshPoints(NamedTuple):
    """Points on a mesh with where they lie."""

    #: (n, 3) positions.
    points: np.ndarray
    #: (n,) triangle index of each point.
    triangles: np.ndarray
    #: (n, 3) barycentric coordinates in the triangle's corners.
    barycentric: np.ndarray
    #: (n, 3) unit normals (of the triangles).
    normals: np.ndarray


def _mesh_points(mesh: Mesh, tris: np.ndarray, bary: np.ndarray) -> MeshPoints:
    tris = np.asarray(tris, dtype=np.int64)
    corners = mesh.vertices[mesh.faces[tris]]  # (n, 3, 3)
    pts = np.ascontiguousarray(np.einsum("nk,nkq->nq", bary, corners))
    return MeshPoints(pts, tris, np.ascontiguousarray(bary), np.ascontiguousarray(mesh.normals[tris]))


# --------------------------------------------------------------------------- files


def load(path: Union[str, "os.PathLike[str]"]) -> Mesh:
    """Read an OBJ, PLY, OFF or STL mesh (through trimesh, else meshio).

    Duplicate vertices (STL stores none shared) are merged; scenes are
    concatenated into one mesh. A missing file raises :class:`FileNotFoundError`.
    """
    name = os.fspath(path)
    if not os.path.exists(name):
        raise FileNotFoundError(f"no such mesh file: {name}")
    ext = os.path.splitext(name)[1].lower()
    if ext not in (".obj", ".ply", ".off", ".stl"):
        raise ParameterError(f"invalid mesh: {name} has extension {ext!r}; meshes are .obj, .ply, .off or .stl")
    trimesh: Any
    try:
        import trimesh
    except ImportError:
        trimesh = None
    if trimesh is not None:
        try:
            tm: Any = trimesh.load(name, force="mesh", process=False)
        except Exception as e:  # noqa: BLE001 - the reader's own message, with the file named
            raise ParameterError(f"invalid mesh: could not read {name}: {e}") from None
        v, f = np.asarray(tm.vertices), np.asarray(tm.faces)
    else:
        try:
            import meshio  # type: ignore[import-untyped]
        except ImportError:
            raise ImportError(_EXTRA.format("read mesh files")) from None
        try:
            mm = meshio.read(name)
        except Exception as e:  # noqa: BLE001
            raise ParameterError(f"invalid mesh: could not read {name}: {e}") from None
        v = np.asarray(mm.points, dtype=np.float64)[:, :3]
        tri = [c.data for c in mm.cells if c.type == "triangle"]
        f = np.concatenate(tri) if tri else np.zeros((0, 3), np.int64)
    if len(f) == 0:
        raise ParameterError(f"invalid mesh: {name} holds no triangles")
    v, f = _merge_duplicates(np.asarray(v, np.float64), np.asarray(f, np.int64))
    return Mesh(v, f)


def _merge_duplicates(v: np.ndarray, f: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Vertices at identical positions merged (STL triangle soups become meshes)."""
    uniq, inverse = np.unique(v, axis=0, return_inverse=True)
    if len(uniq) == len(v):
        return v, f
    return uniq, inverse.reshape(-1)[f]


def write_ply(path: Union[str, "os.PathLike[str]"], points: Any, normals: Any = None) -> None:
    """Write points (and unit normals) as a binary little-endian PLY point cloud.

    Readable by trimesh, meshio, Open3D, MeshLab and CloudCompare: one
    ``vertex`` element with float64 ``x y z`` (and ``nx ny nz``).
    """
    p = _points3(points)
    if not np.isfinite(p).all():
        raise ParameterError("invalid points: PLY output needs finite points")
    cols = [p]
    props = ["x", "y", "z"]
    if normals is not None:
        nrm = _points3(normals)
        if nrm.shape != p.shape:
            raise ParameterError(f"invalid normals: need shape {p.shape}, got {nrm.shape}")
        cols.append(nrm)
        props += ["nx", "ny", "nz"]
    data = np.ascontiguousarray(np.hstack(cols), dtype="<f8")
    header = "ply\nformat binary_little_endian 1.0\ncomment written by pointillist\n"
    header += f"element vertex {len(p)}\n" + "".join(f"property double {q}\n" for q in props) + "end_header\n"
    with open(path, "wb") as fh:
        fh.write(header.encode("ascii"))
        fh.write(data.tobytes())


def read_ply_points(path: Union[str, "os.PathLike[str]"]) -> Tuple[np.ndarray, Optional[np.ndarray]]:
    """Read back what :func:`write_ply` wrote: ``(points, normals or None)``."""
    with open(path, "rb") as fh:
        raw = fh.read()
    end = raw.index(b"end_header\n") + len(b"end_header\n")
    lines = raw[:end].decode("ascii").splitlines()
    n = next(int(x.split()[2]) for x in lines if x.startswith("element vertex"))
    props = [x.split()[2] for x in lines if x.startswith("property")]
    data = np.frombuffer(raw[end:], dtype="<f8", count=n * len(props)).reshape(n, len(props))
    return data[:, :3].copy(), (data[:, 3:6].copy() if len(props) >= 6 else None)


# --------------------------------------------------------------------------- test meshes


def icosphere(subdivisions: int = 3, radius: float = 1.0) -> Mesh:
    """The icosahedron subdivided ``subdivisions`` times (20·4^k triangles), on a sphere.

    Outward (counter-clockwise) winding.
    """
    k = _as_int("subdivisions", subdivisions)
    if not 0 <= k <= 8:
        raise ParameterError(f"invalid subdivisions: {k} is outside 0..=8")
    t = (1 + 5**0.5) / 2
    v = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t], [0, 1, -t]]
    v += [[t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]
    faces = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2]]
    faces += [[10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5]]
    faces += [[2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]

    # Norms by IEEE arithmetic in a fixed order, not np.linalg.norm: its BLAS
    # dot rounds differently across NumPy/OpenBLAS builds (the golden mesh
    # cases moved in their last digits with NumPy 2.4).
    def unit(x: Any) -> np.ndarray:
        a = np.array(x, float)
        return a / math.sqrt(float(a[0]) * float(a[0]) + float(a[1]) * float(a[1]) + float(a[2]) * float(a[2]))

    verts = [unit(x) for x in v]
    f = np.array(faces, np.int64)
    for _ in range(k):
        cache: Dict[Tuple[int, int], int] = {}

        def mid(a: int, b: int) -> int:
            key = (min(a, b), max(a, b))
            if key not in cache:
                verts.append(unit(verts[a] + verts[b]))
                cache[key] = len(verts) - 1
            return cache[key]

        nf = []
        for a, b, c in f:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            nf += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        f = np.array(nf, np.int64)
    return Mesh(np.array(verts) * float(radius), f)


def torus(major: int = 48, minor: int = 24, radii: Tuple[float, float] = (1.0, 0.35)) -> Mesh:
    """A torus of ``major × minor × 2`` triangles (genus 1)."""
    a, b = _as_int("major", major), _as_int("minor", minor)
    if a < 3 or b < 3:
        raise ParameterError("invalid torus: major and minor need at least 3 segments")
    big, small = radii
    u, w = np.meshgrid(np.arange(a) * 2 * np.pi / a, np.arange(b) * 2 * np.pi / b, indexing="ij")
    v = np.stack(
        [(big + small * np.cos(w)) * np.cos(u), (big + small * np.cos(w)) * np.sin(u), small * np.sin(w)], -1
    ).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(a), np.arange(b), indexing="ij")
    p00, p10 = i * b + j, ((i + 1) % a) * b + j
    p01, p11 = i * b + (j + 1) % b, ((i + 1) % a) * b + (j + 1) % b
    f = np.concatenate([np.stack([p00, p10, p11], -1).reshape(-1, 3), np.stack([p00, p11, p01], -1).reshape(-1, 3)])
    return Mesh(v, f)


# --------------------------------------------------------------------------- conformal map


@dataclasses.dataclass(frozen=True)
class ConformalMap:
    """A conformal map of a genus-0 mesh to the unit sphere and its quality.

    Attributes
    ----------
    sphere_vertices : (V, 3) array
        The image of every vertex (unit vectors, Möbius-centred).
    angle_distortion : float
        Mean relative change of the triangle angles, mean |α' − α| / α over all corners.
    max_angle_distortion : float
        The largest relative change of a corner angle.
    flipped : int
        Spherical triangles whose orientation is reversed or collapsed.
    area_ratio : float
        Largest over smallest ratio (spherical area / mesh area) of the triangles.
    steps : int
        Flow steps taken.
    """

    sphere_vertices: np.ndarray
    angle_distortion: float
    max_angle_distortion: float
    flipped: int
    area_ratio: float
    steps: int


def _angles(p: np.ndarray, f: np.ndarray) -> np.ndarray:
    a, b, c = p[f[:, 0]], p[f[:, 1]], p[f[:, 2]]

    def ang(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
        u, w = y - x, z - x
        cos = (u * w).sum(1) / (np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1))
        return np.arccos(np.clip(cos, -1.0, 1.0))

    return np.stack([ang(a, b, c), ang(b, c, a), ang(c, a, b)], 1)


def _cotan_laplacian(p: np.ndarray, f: np.ndarray) -> Any:
    import scipy.sparse as sp

    n = len(p)
    rows, cols, vals = [], [], []
    for k in range(3):
        i, j, o = f[:, (k + 1) % 3], f[:, (k + 2) % 3], f[:, k]
        u, w = p[i] - p[o], p[j] - p[o]
        cot = (u * w).sum(1) / np.maximum(np.linalg.norm(np.cross(u, w), axis=1), 1e-300)
        rows += [i, j]
        cols += [j, i]
        vals += [0.5 * cot, 0.5 * cot]
    r, c, v = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
    off = sp.csr_matrix((v, (r, c)), shape=(n, n))
    return off - sp.diags(np.asarray(off.sum(axis=1)).ravel())


def _mass(p: np.ndarray, f: np.ndarray) -> np.ndarray:
    a = 0.5 * np.linalg.norm(np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]]), axis=1)
    m = np.zeros(len(p))
    np.add.at(m, f.ravel(), np.repeat(a / 3.0, 3))
    return m


def _normalise(x: np.ndarray, f: np.ndarray) -> np.ndarray:
    m = _mass(x, f)
    x = x - (m[:, None] * x).sum(0) / m.sum()
    return x * np.sqrt(4 * np.pi / m.sum())


def _mobius_centre(s: np.ndarray, w: np.ndarray, iterations: int = 200) -> np.ndarray:
    """Möbius centring (Baden, Crane, Kazhdan 2018): the hyperbolic translation
    φ_c(x) = (1 − |c|²)(x − c)/|x − c|² − c applied until the ``w``-weighted
    centre of mass of the points is at the origin."""
    w = w / w.sum()
    for _ in range(iterations):
        c = (w[:, None] * s).sum(0)
        if np.linalg.norm(c) < 1e-12:
            break
        c = c * min(1.0, 0.9 / max(float(np.linalg.norm(c)), 1e-300))  # stay inside the ball
        d = s - c
        s = (1 - c @ c) * d / (d * d).sum(1, keepdims=True) - c
        s /= np.linalg.norm(s, axis=1, keepdims=True)
    return s


def conformal_map(mesh: Mesh, *, steps: int = 30, time_step: float = 10.0, tolerance: float = 5e-3) -> ConformalMap:
    """Conformal map of a closed genus-0 mesh to the unit sphere.

    Conformalized mean-curvature flow (Kazhdan, Solomon, Ben-Chen 2012, eq. 4):
    each step solves (M_t − δ L₀) x_{t+1} = M_t x_t, with L₀ the cotangent
    Laplacian of the input (held fixed, which keeps the flow conformal and free
    of the singularities of plain mean-curvature flow) and M_t the lumped mass
    of the current surface, renormalised to area 4π about its centroid (so δ is
    in units of that sphere). The flow stops when every vertex is within
    ``tolerance`` of the mean radius, when a step moves no vertex by more than
    ``tolerance / 5``, or after ``steps``. The vertices are projected to S² and Möbius-centred (Baden,
    Crane, Kazhdan 2018) so the mesh's area measure has its centre of mass at
    the origin. Sparse solves: ``scipy.sparse.linalg.splu``.

    Raises
    ------
    ParameterError
        A mesh that is not closed, connected, consistently oriented, edge-manifold
        and of genus 0 (Euler characteristic 2).

    References
    ----------
    .. [1] M. Kazhdan, J. Solomon, M. Ben-Chen (2012). Can mean-curvature flow be
       modified to be non-singular? Computer Graphics Forum 31(5):1745–1754.
       doi:10.1111/j.1467-8659.2012.03179.x
    .. [2] A. Baden, K. Crane, M. Kazhdan (2018). Möbius registration. Computer
       Graphics Forum 37(5):211–220. doi:10.1111/cgf.13503
    """
    key = ("conformal", steps, time_step, tolerance)
    cached = mesh._cache.get(key)  # type: ignore[attr-defined]
    if cached is not None:
        return cached
    _core.mesh_check_sphere_like(mesh.vertices, mesh.faces)
    try:
        import scipy.sparse as sp
        from scipy.sparse.linalg import splu
    except ImportError:
        raise ImportError(_EXTRA.format("compute conformal maps")) from None
    f = mesh.faces
    # Outward winding (the core checked it is consistent).
    vol = np.einsum("ij,ij->i", mesh.vertices[f[:, 0]], np.cross(mesh.vertices[f[:, 1]], mesh.vertices[f[:, 2]])).sum()
    if vol < 0:
        raise ParameterError("invalid mesh: the triangles wind inwards (negative volume); flip the faces")
    x = _normalise(mesh.vertices.astype(np.float64), f)
    lap = _cotan_laplacian(x, f).tocsc()
    taken = 0
    while taken < steps:
        taken += 1
        m = _mass(x, f)
        a = (sp.diags(m) - time_step * lap).tocsc()
        lu = splu(a)
        new = _normalise(lu.solve(m[:, None] * x), f)
        moved = float(np.linalg.norm(new - x, axis=1).max())
        x = new
        r = np.linalg.norm(x, axis=1)
        if np.abs(r / r.mean() - 1).max() < tolerance or moved < tolerance / 5:
            break
    s = x / np.linalg.norm(x, axis=1, keepdims=True)
    s = _mobius_centre(s, mesh.vertex_areas())
    det = np.einsum("ij,ij->i", s[f[:, 0]], np.cross(s[f[:, 1]], s[f[:, 2]]))
    a0, a1 = _angles(mesh.vertices, f), _angles(s, f)
    rel = np.abs(a1 - a0) / a0
    sphere_area = 0.5 * np.linalg.norm(np.cross(s[f[:, 1]] - s[f[:, 0]], s[f[:, 2]] - s[f[:, 0]]), axis=1)
    ratio = sphere_area / mesh.areas
    out = ConformalMap(
        sphere_vertices=np.ascontiguousarray(s),
        angle_distortion=float(rel.mean()),
        max_angle_distortion=float(rel.max()),
        flipped=int((det <= 0).sum()),
        area_ratio=float(ratio.max() / max(ratio.min(), 1e-300)),
        steps=taken,
    )
    mesh._cache[key] = out  # type: ignore[attr-defined]
    return out


# --------------------------------------------------------------------------- geodesics


def _edge_lengths(p: np.ndarray, f: np.ndarray) -> np.ndarray:
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    e = np.unique(e, axis=0)
    return np.asarray(np.linalg.norm(p[e[:, 0]] - p[e[:, 1]], axis=1))


class HeatGeodesics:
    """Geodesic distances on a mesh by the heat method (Crane, Weischedel, Wardetzky 2013).

    For a source vertex s: one backward-Euler heat step (M − t L) u = δ_s with
    t = ``t_coef`` · h² (h the mean edge length, L the cotangent Laplacian, M
    the lumped mass), the normalised field X = −∇u / |∇u| per triangle, and the
    Poisson equation L φ = ∇·X; the distance is φ − φ(s). Both systems are
    factorised once and reused for every source.

    ``backend="potpourri3d"`` runs the same method in geometry-central (its
    ``MeshHeatMethodDistanceSolver`` with the plain cotangent Laplacian,
    ``use_robust=False``, so both backends discretise alike); ``"scipy"`` is
    this module's own implementation (``scipy.sparse.linalg.splu``); ``"auto"``
    takes potpourri3d when it is installed. On an icosphere of 5,120 triangles
    the distances are within 3.5 % of the great-circle distance beyond four
    edge lengths from the source, and within 1 % on average (tests/test_mesh_geodesic.py);
    near the source (within a few edge lengths) the error is larger, as the
    method smooths at the scale √t = h.

    Meshes with a boundary get Neumann conditions (the paper's simplest choice).

    Raises
    ------
    ParameterError
        A non-manifold mesh, or an unknown backend.
    ImportError
        ``backend="potpourri3d"`` without potpourri3d, or no scipy for ``"scipy"``.

    References
    ----------
    .. [1] K. Crane, C. Weischedel, M. Wardetzky (2013). Geodesics in heat: a new
       approach to computing distance based on heat flow. ACM TOG 32(5):152.
       doi:10.1145/2516971.2516977
    """

    def __init__(
        self, mesh: Mesh, *, t_coef: float = 1.0, backend: Literal["auto", "potpourri3d", "scipy"] = "auto"
    ) -> None:
        if not isinstance(mesh, Mesh):
            raise ParameterError(f"invalid mesh: expected a pointillist.mesh.Mesh, got {type(mesh).__name__}")
        tc = float(t_coef)
        if not (np.isfinite(tc) and tc > 0):
            raise ParameterError(f"invalid t_coef: {t_coef} must be positive and finite")
        if backend not in ("auto", "potpourri3d", "scipy"):
            raise ParameterError(f"invalid backend: {backend!r} is not one of auto, potpourri3d, scipy")
        topo = mesh.topology()
        if topo["nonmanifold_edges"]:
            raise ParameterError(
                f"invalid mesh: {topo['nonmanifold_edges']} edges are non-manifold (shared by 3 or more "
                "triangles); geodesic distances need a manifold mesh"
            )
        self.mesh, self.t_coef = mesh, tc
        pp3d: Any = None
        if backend in ("auto", "potpourri3d"):
            try:
                import potpourri3d  # type: ignore[import-untyped]

                pp3d = potpourri3d
            except ImportError:
                if backend == "potpourri3d":
                    raise ImportError(_EXTRA.format("use the potpourri3d heat method")) from None
        self.backend = "potpourri3d" if pp3d is not None else "scipy"
        v, f = mesh.vertices, mesh.faces
        h = float(_edge_lengths(v, f).mean())
        self.time = tc * h * h
        if pp3d is not None:
            self._pp = pp3d.MeshHeatMethodDistanceSolver(v, f, t_coef=tc, use_robust=False)
            return
        try:
            import scipy.sparse as sp
            from scipy.sparse.linalg import splu
        except ImportError:
            raise ImportError(_EXTRA.format("compute heat-method geodesics")) from None
        nv, nf = len(v), len(f)
        lap = _cotan_laplacian(v, f).tocsc()
        mass = _mass(v, f)
        self._mass = mass
        self._heat = splu((sp.diags(mass) - self.time * lap).tocsc())
        # −L is positive semi-definite with the constants as kernel; a tiny
        # mass shift makes it invertible (the right side is made compatible).
        self._poisson = splu((-lap + 1e-10 * sp.diags(mass / mass.mean())).tocsc())
        a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
        nrm = np.cross(b - a, c - a)
        twice = np.linalg.norm(nrm, axis=1)
        unit = nrm / twice[:, None]
        rows, cols, vals = [], [], []
        drows, dcols, dvals = [], [], []
        fi = np.arange(nf)
        for k in range(3):
            i, j, o = f[:, k], f[:, (k + 1) % 3], f[:, (k + 2) % 3]
            # ∇u = Σ_k u_k (N̂ × e_k) / 2A, e_k the edge opposite corner k (counter-clockwise).
            g = np.cross(unit, v[o] - v[j]) / twice[:, None]

            # (∇·X)_i = ½ Σ_faces [cot θ_o (e_ij · X) + cot θ_j (e_io · X)].
            def cot(at: np.ndarray, p: np.ndarray, q: np.ndarray) -> np.ndarray:
                u, w = v[p] - v[at], v[q] - v[at]
                return np.asarray((u * w).sum(1) / np.linalg.norm(np.cross(u, w), axis=1))

            w = 0.5 * (cot(o, i, j)[:, None] * (v[j] - v[i]) + cot(j, o, i)[:, None] * (v[o] - v[i]))
            for q in range(3):
                rows.append(3 * fi + q)
                cols.append(i)
                vals.append(g[:, q])
                drows.append(i)
                dcols.append(3 * fi + q)
                dvals.append(w[:, q])
        cat = np.concatenate
        self._grad = sp.csr_matrix((cat(vals), (cat(rows), cat(cols))), shape=(3 * nf, nv))
        self._div = sp.csr_matrix((cat(dvals), (cat(drows), cat(dcols))), shape=(nv, 3 * nf))

    def distances(self, sources: Any) -> np.ndarray:
        """Distances from each source vertex to every vertex: a (V, k) array (column c from ``sources[c]``)."""
        src = np.asarray(sources, dtype=np.int64).ravel()
        nv = len(self.mesh.vertices)
        if src.size and (src.min() < 0 or src.max() >= nv):
            raise ParameterError(f"invalid sources: vertex indices must lie in 0..{nv}")
        out = np.empty((nv, len(src)))
        if self.backend == "potpourri3d":
            for c, one in enumerate(src):
                out[:, c] = self._pp.compute_distance(int(one))
            return out
        nf = len(self.mesh.faces)
        batch = int(max(1, min(256, (1 << 22) // max(3 * nf, 1))))
        for lo in range(0, len(src), batch):
            s = src[lo : lo + batch]
            # One right side at a time: SuperLU's multi-column solve is about 10x slower per column.
            u = np.empty((nv, len(s)))
            e = np.zeros(nv)
            for c, k in enumerate(s):
                e[k] = 1.0
                u[:, c] = self._heat.solve(e)
                e[k] = 0.0
            g = np.asarray(self._grad @ u).reshape(nf, 3, len(s))
            x = -g / np.maximum(np.linalg.norm(g, axis=1, keepdims=True), 1e-300)
            div = np.asarray(self._div @ x.reshape(3 * nf, len(s)))
            # A compatible right side (Σ = 0; boundaries make the flux non-zero).
            div -= self._mass[:, None] * (div.sum(0) / self._mass.sum())[None, :]
            phi = np.empty_like(div)
            for c in range(len(s)):
                phi[:, c] = self._poisson.solve(-div[:, c])
            out[:, lo : lo + len(s)] = phi - phi[s, np.arange(len(s))][None, :]
        return out

    def distance(self, source: int) -> np.ndarray:
        """Distances (V,) from vertex ``source`` to every vertex."""
        return self.distances([_as_int("source", source)])[:, 0]


def geodesic_distance(
    mesh: Mesh, source: int, *, t_coef: float = 1.0, backend: Literal["auto", "potpourri3d", "scipy"] = "auto"
) -> np.ndarray:
    """Heat-method geodesic distances (V,) from vertex ``source``; see :class:`HeatGeodesics`.

    >>> import numpy as np, pointillist as pt
    >>> m = pt.mesh.icosphere(3)
    >>> d = pt.mesh.geodesic_distance(m, 0, backend="scipy")
    >>> exact = np.arccos(np.clip(m.vertices @ m.vertices[0], -1, 1))
    >>> bool(np.abs(d - exact).mean() < 0.03 and np.abs(d - exact).max() < 0.06)
    True
    """
    return HeatGeodesics(mesh, t_coef=t_coef, backend=backend).distance(source)


def heat_pair_distances(
    mesh: Mesh,
    points: np.ndarray,
    triangles: np.ndarray,
    barycentric: np.ndarray,
    reach: float,
    *,
    backend: Literal["auto", "potpourri3d", "scipy"] = "auto",
) -> np.ndarray:
    """Geodesic distances between the pairs of surface points closer than ``reach``: (k, 3) rows i, j, d (i < j).

    Pairs are searched in R³ (a geodesic is never shorter than the chord).
    The heat method's vertex-to-vertex distances D (symmetrised,
    :class:`HeatGeodesics`) are interpolated over both triangles,
    g = Σ_ab β_a(p) β_b(q) D_ab. Where g is within one mean edge length h of
    the chord |p − q| (or the triangles share a vertex), the points are joined
    along the surface and the distance is the chord: inside a triangle that is
    the geodesic, on a smooth surface it undershoots by a second-order amount
    (θ²/24 of the arc on a sphere, 0.4 % at θ = 0.3), while the heat method,
    smooth at the scale h, overshoots it by up to a third within a few edge
    lengths of the source. Elsewhere the distance is g, the heat method's
    geodesic (its error plus O(h²/d) from the interpolation): so a thin gap
    between sheets that are far apart along the surface is not crossed, and a
    fold longer than about h is measured around.
    """
    try:
        from scipy.spatial import cKDTree
    except ImportError:
        raise ImportError(_EXTRA.format("compute geodesic neighbours")) from None
    pr = cKDTree(points).query_pairs(float(reach), output_type="ndarray").astype(np.int64)
    if len(pr) == 0:
        return np.zeros((0, 3))
    pr = pr[np.lexsort((pr[:, 1], pr[:, 0]))]
    i, j = pr[:, 0], pr[:, 1]
    d = np.linalg.norm(points[i] - points[j], axis=1)
    fi, fj = mesh.faces[triangles[i]], mesh.faces[triangles[j]]
    far = ~(fi[:, :, None] == fj[:, None, :]).any(axis=(1, 2))
    if far.any():
        a = np.broadcast_to(fi[far][:, :, None], (int(far.sum()), 3, 3)).ravel()
        b = np.broadcast_to(fj[far][:, None, :], (int(far.sum()), 3, 3)).ravel()
        src, dst = np.concatenate([a, b]), np.concatenate([b, a])
        sources, pos = np.unique(src, return_inverse=True)
        order = np.argsort(pos, kind="stable")
        bounds = np.searchsorted(pos[order], np.arange(len(sources) + 1))
        vals = np.empty(len(src))
        heat = HeatGeodesics(mesh, backend=backend)
        step = 256
        for lo in range(0, len(sources), step):
            phi = heat.distances(sources[lo : lo + step])
            sel = order[bounds[lo] : bounds[min(lo + step, len(sources))]]
            vals[sel] = phi[dst[sel], pos[sel] - lo]
        half = len(a)
        dbar = (0.5 * (vals[:half] + vals[half:])).reshape(-1, 3, 3)
        g = np.einsum("pa,pb,pab->p", barycentric[i[far]], barycentric[j[far]], dbar)
        h = float(_edge_lengths(mesh.vertices, mesh.faces).mean())
        chord = d[far]
        d[far] = np.where(g <= chord + h, chord, np.maximum(chord, g))
    return np.ascontiguousarray(np.stack([i.astype(np.float64), j.astype(np.float64), d], axis=1))


# --------------------------------------------------------------------------- samplers


def _resolve_mesh(mesh: Any) -> Mesh:
    if isinstance(mesh, Mesh):
        return mesh
    if isinstance(mesh, (str, os.PathLike)):
        return load(mesh)
    raise ParameterError(f"invalid mesh: expected a pointillist.mesh.Mesh or a file path, got {type(mesh).__name__}")


def _face_weights(mesh: Mesh, density: Any) -> Optional[np.ndarray]:
    if density is None:
        return None
    d = np.ascontiguousarray(np.asarray(density, dtype=np.float64)).ravel()
    if len(d) == len(mesh.faces):
        return d
    if len(d) == len(mesh.vertices):
        return np.ascontiguousarray(d[mesh.faces].mean(axis=1))
    raise ParameterError(
        f"invalid density: need one value per face ({len(mesh.faces)}) or per vertex ({len(mesh.vertices)}), got {len(d)}"
    )


def _uniform_unit(seed: int, stream: int, n: int, dim: int) -> np.ndarray:
    """Seeded i.i.d. uniforms for candidates and targets (the core's white noise)."""
    return _core.white_noise(dim, _core.derive_seed(seed, "block", stream), n)


class _MeshSampler(Sampler):
    domain: ClassVar[str] = "mesh"
    mesh: Any
    _mesh: Mesh

    def _set_mesh(self, mesh: Any) -> None:
        object.__setattr__(self, "mesh", mesh)
        object.__setattr__(self, "_mesh", _resolve_mesh(mesh))
        object.__setattr__(self, "dim", 3)

    def _positional(self) -> List[str]:
        return ["mesh"]

    def sample_on_mesh(self, n: int) -> MeshPoints:
        """``n`` points with their triangles, barycentric coordinates and normals."""
        n = _as_int("n", n)
        if n < 0:
            raise ParameterError(f"invalid n: {n} is negative; n must be >= 0")
        return self._on_mesh(n)

    def _on_mesh(self, n: int) -> MeshPoints:
        raise NotImplementedError

    def _sample(self, n: int) -> np.ndarray:
        if n < 0:
            raise ParameterError(f"invalid n: {n} is negative; n must be >= 0")
        return self._on_mesh(n).points


class MeshUniform(_MeshSampler):
    """Uniform points on a triangle mesh from any unit-cube sampler, stratification kept.

    The first coordinate picks a triangle by the inverse CDF of the triangle areas
    (times ``density``) and is rescaled within that triangle's CDF interval; the
    next two are warped onto the triangle by Heitz's (2019) low-distortion
    square-to-triangle map, which is measure-preserving and keeps strata compact.
    With a 2D ``sampler`` the rescaled first coordinate is reused as the warp's
    first coordinate (so a 2D stratified or low-discrepancy set stays so on the
    surface).

    Parameters
    ----------
    mesh : Mesh or str
        The surface: a pointillist.mesh.Mesh or a mesh file (.obj, .ply, .off, .stl).
    sampler : str
        The registry name of a unit-cube sampler, used in 3 dimensions (or 2
        where it only has 2, e.g. ``pmj02``): ``white_noise``, ``sobol`` (Owen-scrambled), ...
    density : array, optional
        Relative density per face (F,) or per vertex (V,, averaged on faces); None is uniform.

    References
    ----------
    .. [1] E. Heitz (2019). A Low-Distortion Map Between Triangle and Square. Technical
       report hal-02073696.
    .. [2] G. Turk (1990). Generating random points in triangles. Graphics Gems, 24–28.
    """

    name = "mesh_uniform"
    randomizations = ("random",)
    sampler: str
    density: Optional[np.ndarray]
    _weights: Optional[np.ndarray]

    def __init__(
        self, mesh: Union[str, Mesh], *, sampler: str = "sobol", density: Any = None, rng: RngLike = None
    ) -> None:
        self._set_mesh(mesh)
        from pointillist.registry import ALL_SAMPLERS

        if sampler not in ALL_SAMPLERS or getattr(ALL_SAMPLERS[sampler], "domain", "") not in ("unit_cube", "torus"):
            raise ParameterError(f"invalid sampler: {sampler!r} is not a unit-cube sampler of the registry")
        object.__setattr__(self, "sampler", sampler)
        object.__setattr__(self, "density", None if density is None else np.asarray(density, dtype=np.float64))
        object.__setattr__(self, "_weights", _face_weights(self._mesh, density))
        self._init_seed(rng, True)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        p: Dict[str, Any] = {"mesh": self.mesh, "sampler": self.sampler}
        if self.density is not None:
            p["density"] = self.density
        return p

    def _unit(self, n: int) -> np.ndarray:
        from pointillist.registry import ALL_SAMPLERS

        cls: Any = ALL_SAMPLERS[self.sampler]
        seed = _core.derive_seed(self.seed or 0, "axis", 0)
        for dim in (3, 2):
            try:
                s = cls(dim, rng=seed)
                break
            except (TypeError, ValueError):
                try:
                    s = cls(rng=seed)
                    break
                except (TypeError, ValueError):
                    continue
        else:  # pragma: no cover - every unit-cube sampler takes dim or none
            raise ParameterError(f"invalid sampler: {self.sampler} cannot make 2D or 3D points")
        import warnings

        from pointillist.errors import BalanceWarning

        with warnings.catch_warnings():
            # n is whatever the caller asks; an unaligned net window is still fine here.
            warnings.simplefilter("ignore", BalanceWarning)
            return np.ascontiguousarray(s.sample(n)[:, :3])

    def _on_mesh(self, n: int) -> MeshPoints:
        u = self._unit(n) if n else np.zeros((0, 3))
        pts, tris, bary = _core.mesh_warp(self._mesh.vertices, self._mesh.faces, u, self._weights)
        return MeshPoints(pts, tris.astype(np.int64), bary, np.ascontiguousarray(self._mesh.normals[tris]))


def _packing_radius(area: float, n: int) -> float:
    """r_max = √(A / (2√3 n)): half the distance of n points of a hexagonal packing on area A."""
    return float(np.sqrt(area / (2 * np.sqrt(3) * max(n, 1))))


class _BlueNoise(_MeshSampler):
    randomizations = ("random",)
    factor: float
    distance: str

    def _init(self, mesh: Any, factor: float, distance: str, rng: RngLike, lo: float) -> None:
        self._set_mesh(mesh)
        f = float(factor)
        if not (lo <= f <= 100.0):
            raise ParameterError(f"invalid factor: {factor} is outside [{lo}, 100]")
        if distance not in ("euclidean", "geodesic", "graph"):
            raise ParameterError(f"invalid distance: {distance!r} is not one of euclidean, geodesic, graph")
        if distance != "euclidean":
            topo = self._mesh.topology()
            if topo["nonmanifold_edges"]:
                raise ParameterError(
                    f"invalid mesh: {topo['nonmanifold_edges']} edges are non-manifold (shared by 3 or more "
                    "triangles); geodesic distances need a manifold mesh"
                )
        object.__setattr__(self, "factor", f)
        object.__setattr__(self, "distance", distance)
        self._init_seed(rng, True)
        self._freeze()

    def _params(self) -> Dict[str, Any]:
        return {"mesh": self.mesh, "factor": self.factor, "distance": self.distance}

    def _candidates(self, n: int) -> Tuple[int, np.ndarray, np.ndarray, np.ndarray]:
        m = int(np.ceil(n * self.factor))
        if m > 1 << 24:
            raise ParameterError(f"invalid n: {m} candidates exceed the limit 2^24; lower n or factor")
        u = _uniform_unit(self.seed or 0, 1, m, 3)
        pts, tris, bary = _core.mesh_warp(self._mesh.vertices, self._mesh.faces, u)
        return m, pts, tris, bary

    def _geo(self, pts: np.ndarray, tris: np.ndarray, bary: np.ndarray, reach: float) -> Dict[str, Any]:
        if self.distance == "graph":
            return {"vertices": self._mesh.vertices, "faces": self._mesh.faces, "triangles": tris}
        if self.distance == "geodesic":
            return {"pairs": heat_pair_distances(self._mesh, pts, tris.astype(np.int64), bary, reach)}
        return {}


class MeshElimination(_BlueNoise):
    """Blue noise on a mesh by weighted sample elimination (Yuksel 2015), exactly n points.

    ``factor · n`` uniform candidates (area-weighted triangles, Heitz's warp) are
    eliminated heaviest first, each weighted by Σ (1 − d/2r_max)^8 over its
    neighbours closer than 2 r_max, r_max = √(A / (2√3 n)) for surface area A
    (Yuksel §5, surfaces). ``distance="geodesic"`` measures along the surface by
    the heat method (:func:`heat_pair_distances`: potpourri3d when installed,
    else this module's scipy implementation), so no neighbour is found across a
    thin gap; ``distance="graph"`` is the older, cheaper option: shortest paths
    through a graph of the candidates and the mesh vertices (edges only between
    points of triangles that touch or of one smooth sheet).

    Parameters
    ----------
    mesh : Mesh or str
        The surface: a pointillist.mesh.Mesh or a mesh file (.obj, .ply, .off, .stl).
    factor : float
        Candidates per output point (1.5..=100).
    distance : {"euclidean", "geodesic", "graph"}
        Straight-line distance in R³, along the surface by the heat method, or
        along a graph through the candidates and the mesh vertices.

    References
    ----------
    .. [1] C. Yuksel (2015). Sample elimination for generating Poisson disk sample
       sets. Computer Graphics Forum 34(2):25–32. doi:10.1111/cgf.12538
    """

    name = "mesh_elimination"

    def __init__(
        self,
        mesh: Union[str, Mesh],
        *,
        factor: float = 5.0,
        distance: Literal["euclidean", "geodesic", "graph"] = "euclidean",
        rng: RngLike = None,
    ) -> None:
        self._init(mesh, factor, distance, rng, 1.5)

    def _on_mesh(self, n: int) -> MeshPoints:
        if n == 0:
            return _mesh_points(self._mesh, np.zeros(0, np.int64), np.zeros((0, 3)))
        m, pts, tris, bary = self._candidates(n)
        r_max = _packing_radius(self._mesh.total_area, n)
        keep = _core.surface_elimination(pts, n, r_max, **self._geo(pts, tris, bary, 2 * r_max)).astype(np.int64)
        return _mesh_points(self._mesh, tris[keep], bary[keep])


class MeshPoissonDisk(_BlueNoise):
    """Poisson-disk points on a mesh by dart throwing over uniform candidates, exactly n points.

    ``factor · n`` uniform candidates are visited in their random order and kept
    when no kept point is closer than r; r is the largest radius (found by
    bisection) that keeps at least n, and a seeded random subset of n is returned,
    so every pair is at least r apart (Euclidean, along the surface by the heat
    method with ``distance="geodesic"``, or along a graph with ``distance="graph"``;
    see :class:`MeshElimination`). ``last_radius`` is not stored (samplers are values):
    :meth:`radius` recomputes it.

    Parameters
    ----------
    mesh : Mesh or str
        The surface: a pointillist.mesh.Mesh or a mesh file (.obj, .ply, .off, .stl).
    factor : float
        Candidates per output point (2..=100).
    distance : {"euclidean", "geodesic", "graph"}
        Straight-line distance in R³, along the surface by the heat method, or
        along a graph through the candidates and the mesh vertices.

    References
    ----------
    .. [1] R. L. Cook (1986). Stochastic sampling in computer graphics. ACM TOG 5(1):51–72.
       doi:10.1145/7529.8927
    """

    name = "mesh_poisson_disk"

    def __init__(
        self,
        mesh: Union[str, Mesh],
        *,
        factor: float = 10.0,
        distance: Literal["euclidean", "geodesic", "graph"] = "euclidean",
        rng: RngLike = None,
    ) -> None:
        self._init(mesh, factor, distance, rng, 2.0)

    def _run(self, n: int) -> Tuple[MeshPoints, float]:
        if n == 0:
            return _mesh_points(self._mesh, np.zeros(0, np.int64), np.zeros((0, 3))), 0.0
        m, pts, tris, bary = self._candidates(n)
        reach = 2 * _packing_radius(self._mesh.total_area, n)
        keep, r = _core.surface_dart_throwing(pts, n, reach, self.seed or 0, **self._geo(pts, tris, bary, reach))
        keep = keep.astype(np.int64)
        return _mesh_points(self._mesh, tris[keep], bary[keep]), float(r)

    def _on_mesh(self, n: int) -> MeshPoints:
        return self._run(n)[0]

    def radius(self, n: int) -> float:
        """The minimum distance guaranteed between the ``n`` points of :meth:`sample`."""
        return self._run(_as_int("n", n))[1]


@dataclasses.dataclass(frozen=True)
class MeshSOTReport(Report):
    """What a :class:`MeshSOT` run did.

    Attributes
    ----------
    iterations, cost, max_move :
        The sphere NESOTS run's (see :class:`~pointillist.ot.SphereSOTReport`).
    angle_distortion : float
        Mean relative corner-angle change of the conformal map.
    flipped : int
        Flipped spherical triangles (0: the run is refused otherwise).
    """

    iterations: int
    cost: float
    max_move: float
    angle_distortion: float
    flipped: int


class MeshSOT(IterativeSampler):
    """Blue noise on a genus-0 mesh by intrinsic sliced optimal transport (NESOTS on S²).

    The mesh is mapped conformally to the sphere (conformalized mean-curvature
    flow, Möbius-centred; :func:`conformal_map`), NESOTS runs on S² towards the
    pushforward of the surface's area measure (times ``density``), given by
    ``target_factor · n`` samples: uniform surface points carried by the map, so
    the target density on a spherical triangle is area_mesh / area_sphere, the
    pullback of the area element; then every sphere point is located on the
    spherical triangulation and carried back by its barycentric coordinates.
    A map with flipped triangles, or a mean angle distortion above
    ``max_angle_distortion``, is refused; genus ≠ 0 is refused.

    Parameters
    ----------
    mesh : Mesh or str
        The closed genus-0 surface: a pointillist.mesh.Mesh or a mesh file (.obj, .ply, .off, .stl).
    iterations, slices : int
        Budget and great circles per iteration of the sphere NESOTS. The defaults
        (500 × 16) are lighter than sphere_sot's: a slice towards target samples
        costs about 3.5 times a uniform one, and on an icosphere (n = 1024) 500 × 16
        reached the cap discrepancy of 500 × 32 (1.32 vs 1.37 times sphere NESOTS').
    target_factor : int
        Target samples per output point (1..=1024).
    density : array, optional
        Relative density per face (F,) or per vertex (V,); None is uniform.
    max_angle_distortion : float
        Refuse a conformal map whose mean relative angle change is larger (0..=1).
    aggregate : {"median", "mean"}
        How a point's per-slice displacements are combined.

    References
    ----------
    .. [1] B. Genest, N. Courty, D. Coeurjolly (2024). Non-Euclidean sliced optimal
       transport sampling. Computer Graphics Forum 43(2) (Eurographics).
    .. [2] M. Kazhdan, J. Solomon, M. Ben-Chen (2012). Can mean-curvature flow be
       modified to be non-singular? Computer Graphics Forum 31(5):1745–1754.
    """

    name = "mesh_sot"
    domain = "mesh"
    randomizations = ("random",)
    report_type = MeshSOTReport
    mesh: Any
    _mesh: Mesh
    _weights: Optional[np.ndarray]

    def __init__(
        self,
        mesh: Union[str, Mesh],
        *,
        iterations: int = 500,
        slices: int = 16,
        target_factor: int = 32,
        density: Any = None,
        max_angle_distortion: float = 0.25,
        aggregate: Literal["median", "mean"] = "median",
        progress: bool = False,
        rng: RngLike = None,
    ) -> None:
        object.__setattr__(self, "mesh", mesh)
        object.__setattr__(self, "_mesh", _resolve_mesh(mesh))
        self.dim = 3
        self.iterations = _as_int("iterations", iterations)
        self.slices = _as_int("slices", slices)
        self.target_factor = _as_int("target_factor", target_factor)
        if not 1 <= self.target_factor <= 1024:
            raise ParameterError(f"invalid target_factor: {self.target_factor} is outside 1..=1024")
        mad = float(max_angle_distortion)
        if not 0.0 <= mad <= 1.0:
            raise ParameterError(f"invalid max_angle_distortion: {max_angle_distortion} is outside [0, 1]")
        self.max_angle_distortion = mad
        if aggregate not in ("median", "mean"):
            raise ParameterError(f"invalid aggregate: {aggregate!r} is not one of median, mean")
        self.aggregate = aggregate
        self.density = None if density is None else np.asarray(density, dtype=np.float64)
        object.__setattr__(self, "_weights", _face_weights(self._mesh, density))
        self.progress = bool(progress)
        self._init_seed(rng, True)
        _core.mesh_check_sphere_like(self._mesh.vertices, self._mesh.faces)
        self._freeze()

    def _positional(self) -> List[str]:
        return ["mesh"]

    def _params(self) -> Dict[str, Any]:
        p: Dict[str, Any] = {
            "mesh": self.mesh,
            "iterations": self.iterations,
            "slices": self.slices,
            "target_factor": self.target_factor,
        }
        if self.density is not None:
            p["density"] = self.density
        p.update(max_angle_distortion=self.max_angle_distortion, aggregate=self.aggregate, progress=self.progress)
        return p

    def conformal_map(self) -> ConformalMap:
        """The map to the sphere, checked (a ParameterError for a bad one)."""
        cm = conformal_map(self._mesh)
        if cm.flipped:
            raise ParameterError(
                f"invalid mesh: the conformal map flips {cm.flipped} of {len(self._mesh.faces)} triangles "
                f"(angle distortion {cm.angle_distortion:.3f}); remesh more evenly or use mesh_elimination"
            )
        if cm.angle_distortion > self.max_angle_distortion:
            raise ParameterError(
                f"invalid mesh: the conformal map's mean angle distortion {cm.angle_distortion:.3f} exceeds "
                f"max_angle_distortion = {self.max_angle_distortion}; remesh or raise it"
            )
        return cm

    def _iterate(self, n: int, tick: Callable[[int], None]) -> Tuple[np.ndarray, Dict[str, Any]]:
        on, fields = self._iterate_on_mesh(n, tick)
        return on.points, fields

    def _iterate_on_mesh(self, n: int, tick: Callable[[int], None]) -> Tuple[MeshPoints, Dict[str, Any]]:
        seed = self.seed or 0
        if n == 0:
            # Validate the budget and slices in the core (as every iterative sampler does).
            _core.sphere_sot(3, self.iterations, self.slices, None, True, False, seed, 0, tick)
            empty = _mesh_points(self._mesh, np.zeros(0, np.int64), np.zeros((0, 3)))
            fields = {"iterations": 0, "cost": 0.0, "max_move": 0.0, "angle_distortion": 0.0, "flipped": 0}
            return empty, fields
        # The core's checks of n (count and memory) first, before the map's work.
        _core.sphere_sot(3, 0, self.slices, None, True, False, seed, n, tick)
        cm = self.conformal_map()
        s, f = cm.sphere_vertices, self._mesh.faces
        m = int(min(max(self.target_factor * n, 4096), 1 << 24))
        u = _uniform_unit(seed, 2, m, 3)
        _, tris, bary = _core.mesh_warp(self._mesh.vertices, f, u, self._weights)
        target = np.einsum("nk,nkq->nq", bary, s[f[tris.astype(np.int64)]])
        target = np.ascontiguousarray(target / np.linalg.norm(target, axis=1, keepdims=True))
        x, fields = _core.sphere_sot(
            3, self.iterations, self.slices, target, self.aggregate == "median", False, seed, n, tick
        )
        t2, b2 = _core.sphere_locate(s, f, x)
        fields = dict(fields)
        fields.update(angle_distortion=cm.angle_distortion, flipped=cm.flipped)
        return _mesh_points(self._mesh, t2, b2), fields

    def sample_on_mesh(self, n: int) -> MeshPoints:
        """``n`` points with their triangles, barycentric coordinates and normals."""
        n = _as_int("n", n)
        if n < 0:
            raise ParameterError(f"invalid n: {n} is negative; n must be >= 0")
        return self._iterate_on_mesh(n, lambda done: None)[0]

    def _sample(self, n: int) -> np.ndarray:
        if n < 0:
            raise ParameterError(f"invalid n: {n} is negative; n must be >= 0")
        return super()._sample(n)


# --------------------------------------------------------------------------- output


def cli_write_ply(path: str, sampler: Any, samplers: List[Any], n: int) -> int:
    """``pointillist sample ... -o pts.ply``: one point cloud with normals (mesh
    samplers: their triangles' normals; sphere samplers: the points themselves)."""
    if len(samplers) != 1:
        raise ParameterError("invalid sets: a .ply file holds one point cloud; use --sets 1 or .npy for several")
    if hasattr(sampler, "sample_on_mesh"):
        on = sampler.sample_on_mesh(n)
        pts, nrm = on.points, on.normals
    else:
        pts = sampler.sample(n)
        if pts.shape[1] != 3:
            raise ParameterError(f"invalid output: .ply holds 3D points; {sampler.name} gave {pts.shape[1]} columns")
        nrm = pts if getattr(sampler, "domain", "") == "sphere" else None
    write_ply(path, pts, nrm)
    print(f"pointillist: {sampler!r:.200}: {len(pts)} points -> {path}", file=sys.stderr)
    return 0


def plot_three_views(
    points: Any, mesh: Optional[Mesh] = None, *, title: Optional[str] = None, size: float = 2.0
) -> Any:
    """A figure of three orthographic views (front x–y, side z–y, top x–z) of 3D
    points, over the mesh's vertices in light grey when given."""
    import matplotlib.pyplot as plt

    p = _points3(points)
    fig, axes = plt.subplots(1, 3, figsize=(12, 4.2))
    for ax, (i, j), label in zip(axes, ((0, 1), (2, 1), (0, 2)), ("front (x, y)", "side (z, y)", "top (x, z)")):
        if mesh is not None:
            ax.scatter(mesh.vertices[:, i], mesh.vertices[:, j], s=0.3, c="0.85", linewidths=0)
        ax.scatter(p[:, i], p[:, j], s=size, c=p[:, 3 - i - j], cmap="viridis", linewidths=0)
        ax.set_aspect("equal")
        ax.set_title(label)
        ax.set_xticks([])
        ax.set_yticks([])
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
