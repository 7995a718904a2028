"""The polyline helpers every distance in the checks and the rating goes through: the KD-tree
distance against the brute-force distance to every segment, and the thinning's tolerance held
against the kept chords (segments), hooks included."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hdcad.solver.polyline import PolylineDistance, segment_distance, simplify


def brute_force(points, vertices, closed):
    """Distance from each point to every segment of the polyline, the smallest."""
    a = vertices if closed else vertices[:-1]
    b = np.roll(vertices, -1, axis=0) if closed else vertices[1:]
    d = [segment_distance(points, a[k], b[k])[0] for k in range(len(a))]
    return np.min(d, axis=0)


def wavy(n, seed, closed):
    """A dense, smooth, wiggly polyline (a closed one round the origin)."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 2 * np.pi, n, endpoint=not closed)
    r = 1.0 + 0.1 * np.sin(3 * t + rng.uniform(0, 6)) + 0.05 * np.cos(7 * t)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), closed=st.booleans())
def test_kd_tree_distance_is_the_brute_force_distance_near_the_line(seed, closed):
    vertices = wavy(400, seed, closed)
    rng = np.random.default_rng(seed + 1)
    shortest = float(np.hypot(*np.diff(vertices, axis=0).T).min())
    # points within the shortest segment's length of the polyline: the helper is exact there
    k = rng.integers(0, len(vertices) - 1, 200)
    normal = rng.normal(size=(200, 2))
    normal /= np.hypot(*normal.T)[:, None]
    points = vertices[k] + 0.5 * (vertices[k + 1] - vertices[k]) + 0.4 * shortest * normal
    dist, foot = PolylineDistance(vertices, closed).nearest(points)
    exact = brute_force(points, vertices, closed)
    np.testing.assert_allclose(dist, exact, rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.hypot(*(points - foot).T), dist, rtol=0, atol=1e-12)


def test_far_points_are_infinite_and_have_no_foot():
    vertices = wavy(100, 3, closed=False)
    dist, foot = PolylineDistance(vertices, closed=False).nearest(np.array([[5.0, 5.0]]), far=0.5)
    assert np.isinf(dist[0]) and np.isnan(foot[0]).all()


def test_simplify_holds_the_tolerance_to_the_kept_segments_hooks_included():
    """A path that runs out and folds back along itself (a hook): every dropped vertex stays
    within the tolerance of the kept polyline (measured to its segments)."""
    out = np.column_stack([np.linspace(0.0, 1.0, 50), np.zeros(50)])
    back = np.column_stack([np.linspace(1.0, 0.6, 20)[1:], np.full(19, 1e-4)])
    up = np.column_stack([np.full(19, 0.6), np.linspace(1e-4, 0.5, 20)[1:]])
    path = np.vstack([out, back, up])
    tol = 1e-3
    kept = simplify(path, tol)
    assert brute_force(path, kept, closed=False).max() <= tol
    # the hook's far end (1, 0) is kept: the line through its neighbours passes it by 1e-4
    assert np.any(np.all(np.isclose(kept, [1.0, 0.0]), axis=1))
