"""Occupancy grid of the base, A*, shortcutting, resampling and reachability."""

import math

import numpy as np
import pytest

from smmp.basegrid import (
    BasePath,
    Box2D,
    Disc2D,
    OccupancyGrid,
    astar,
    blocked_predicate,
    circumradius,
    path_length,
    resample_path,
    segment_free,
    shortcut_path,
)

RES = 0.1
LOWER, UPPER = (0.0, 0.0), (6.0, 4.0)


def wall_scene(gap: bool = True):
    """A wall at x = 3 across the arena, with a 1 m gap at y ∈ [1.5, 2.5] if ``gap``."""
    if gap:
        obstacles = [Box2D((3.0, 0.75), (0.1, 0.75)), Box2D((3.0, 3.25), (0.1, 0.75))]
    else:
        obstacles = [Box2D((3.0, 2.0), (0.1, 2.0))]
    predicate = blocked_predicate(obstacles, footprint=0.2)
    return OccupancyGrid.from_predicate(LOWER, UPPER, predicate, resolution=RES)


def dense_points(points, step=0.01):
    out = [points[:1]]
    for a, b in zip(points[:-1], points[1:]):
        k = max(2, int(np.ceil(np.linalg.norm(b - a) / step)) + 1)
        out.append(np.linspace(a, b, k)[1:])
    return np.concatenate(out)


def test_grid_covers_the_arena_and_marks_obstacle_cells():
    grid = wall_scene()
    assert grid.shape == (60, 40)
    np.testing.assert_allclose(grid.upper, UPPER)
    assert not grid.is_free([[3.0, 0.5]])[0]  # inside the wall
    assert not grid.is_free([[3.25, 0.5]])[0]  # within the footprint radius of it
    assert grid.is_free([[3.0, 2.0]])[0]  # in the gap
    assert not grid.is_free([[-1.0, 2.0]])[0]  # outside the grid


def test_path_around_a_wall_goes_through_the_gap_and_stays_free():
    grid = wall_scene()
    start, goal = np.array([1.0, 0.5]), np.array([5.0, 3.5])
    path = astar(grid, start, goal)
    assert isinstance(path, BasePath)
    np.testing.assert_array_equal(path.points[0], start)
    np.testing.assert_array_equal(path.points[-1], goal)
    assert not path.start_snapped and not path.goal_snapped
    # every cell on the raw A* path is free, and so is every point of the shortcut path
    assert not grid.blocked[path.cells[:, 0], path.cells[:, 1]].any()
    assert grid.is_free(dense_points(path.points)).all()
    # it crosses x = 3 inside the gap
    dense = dense_points(path.points)
    near_wall = dense[np.abs(dense[:, 0] - 3.0) < 0.05]
    assert len(near_wall) and np.all((near_wall[:, 1] > 1.5) & (near_wall[:, 1] < 2.5))
    # shortcutting only shortens, and beats the straight-line lower bound sensibly
    raw = path_length(np.concatenate([start[None], grid.centre_of(path.cells[1:-1]), goal[None]]))
    assert path.length <= raw + 1e-9
    assert path.length >= np.linalg.norm(goal - start)


def test_no_path_when_the_gap_is_closed():
    grid = wall_scene(gap=False)
    assert astar(grid, [1.0, 0.5], [5.0, 3.5]) is None
    assert not grid.reachable([1.0, 0.5], [5.0, 3.5])
    assert grid.reachable([1.0, 0.5], [1.0, 3.5])


def test_resampled_path_has_T_points_from_start_to_goal_equally_spaced():
    grid = wall_scene()
    start, goal = np.array([1.0, 0.5]), np.array([5.0, 3.5])
    path = astar(grid, start, goal)
    wp = resample_path(path.points, 30)
    assert wp.shape == (30, 2)
    np.testing.assert_array_equal(wp[0], start)
    np.testing.assert_array_equal(wp[-1], goal)
    steps = np.linalg.norm(np.diff(wp, axis=0), axis=1)
    # equal arc length: chords can only be shorter where the polyline turns
    assert steps.max() == pytest.approx(path.length / 29, rel=1e-9)
    assert steps.sum() == pytest.approx(path.length, rel=0.02)
    assert grid.is_free(wp).all()


def test_resample_degenerate_paths():
    np.testing.assert_array_equal(resample_path(np.array([[1.0, 2.0]]), 4), np.tile([1.0, 2.0], (4, 1)))
    same = np.array([[1.0, 2.0], [1.0, 2.0]])
    np.testing.assert_array_equal(resample_path(same, 3), np.tile([1.0, 2.0], (3, 1)))
    with pytest.raises(ValueError):
        resample_path(same, 1)


def test_blocked_start_and_goal_are_snapped_within_the_radius_and_reported():
    grid = wall_scene()
    start = np.array([2.75, 0.5])  # 0.15 m from the wall face: inside the 0.2 m inflation
    assert not grid.is_free([start])[0]
    path = astar(grid, start, [5.0, 3.5], snap_radius=0.3)
    assert path is not None and path.start_snapped and not path.goal_snapped
    np.testing.assert_array_equal(path.points[0], start)  # still begins at the true start
    assert grid.is_free(dense_points(path.points[1:])).all()
    # deep inside the wall, nothing free within the radius: no path, not an exception
    assert astar(grid, [3.0, 0.5], [5.0, 3.5], snap_radius=0.1) is None
    assert not grid.reachable([3.0, 0.5], [5.0, 3.5], snap_radius=0.1)


def test_no_corner_cutting_between_diagonal_blocked_cells():
    blocked = np.zeros((3, 3), bool)
    blocked[1, 0] = blocked[0, 1] = True  # (0,0) touches the rest only through a corner
    grid = OccupancyGrid(lower=np.zeros(2), resolution=1.0, blocked=blocked)
    assert astar(grid, [0.5, 0.5], [2.5, 2.5], snap_radius=0.0) is None
    assert not grid.reachable([0.5, 0.5], [2.5, 2.5], snap_radius=0.0)
    assert not segment_free(grid, [0.5, 0.5], [1.5, 1.5])  # passes the blocked corner exactly


def test_segment_free_sees_every_touched_cell():
    blocked = np.zeros((5, 5), bool)
    blocked[2, 3] = True
    grid = OccupancyGrid(lower=np.zeros(2), resolution=1.0, blocked=blocked)
    assert segment_free(grid, [0.5, 0.5], [4.5, 0.5])
    assert not segment_free(grid, [0.5, 2.5], [4.5, 4.5])  # clips cell (2, 3)
    assert segment_free(grid, [0.5, 0.5], [4.5, 2.9])
    assert not segment_free(grid, [0.5, 0.5], [5.5, 0.5])  # leaves the grid


def test_component_cache_agrees_with_astar_on_random_maps():
    rng = np.random.default_rng(7)
    for trial in range(4):
        obstacles = [
            Box2D(tuple(rng.uniform(0.5, 5.5, 2)), tuple(rng.uniform(0.1, 1.0, 2)), float(rng.uniform(0, np.pi)))
            for _ in range(10)
        ] + [Disc2D(tuple(rng.uniform(0.5, 5.5, 2)), float(rng.uniform(0.2, 0.6))) for _ in range(4)]
        grid = OccupancyGrid.from_predicate(LOWER, UPPER, blocked_predicate(obstacles, 0.15), resolution=0.15)
        points = rng.uniform([0, 0], [6, 4], (24, 2))
        for a, b in zip(points[::2], points[1::2]):
            found = astar(grid, a, b, snap_radius=0.2, shortcut=False)
            assert grid.reachable(a, b, snap_radius=0.2) == (found is not None), (trial, a, b)


def test_determinism():
    def run():
        rng = np.random.default_rng(3)
        obstacles = [Box2D(tuple(rng.uniform(0.5, 5.5, 2)), (0.4, 0.3), float(rng.uniform(0, 3))) for _ in range(8)]
        grid = OccupancyGrid.from_predicate(LOWER, UPPER, blocked_predicate(obstacles, 0.2), resolution=0.15)
        return grid, astar(grid, [0.3, 0.3], [5.7, 3.7], snap_radius=0.5)

    (g1, p1), (g2, p2) = run(), run()
    np.testing.assert_array_equal(g1.blocked, g2.blocked)
    assert (p1 is None) == (p2 is None)
    if p1 is not None:
        np.testing.assert_array_equal(p1.cells, p2.cells)
        np.testing.assert_array_equal(p1.points, p2.points)


def test_shortcut_keeps_endpoints_and_free_segments():
    grid = wall_scene()
    path = astar(grid, [1.0, 0.5], [5.0, 3.5], shortcut=False)
    short = shortcut_path(grid, path.points)
    np.testing.assert_array_equal(short[0], path.points[0])
    np.testing.assert_array_equal(short[-1], path.points[-1])
    assert len(short) < len(path.points)
    assert all(segment_free(grid, a, b) for a, b in zip(short[:-1], short[1:]))
    assert path_length(short) <= path.length + 1e-9


def test_start_equals_goal():
    grid = wall_scene()
    path = astar(grid, [1.0, 1.0], [1.0, 1.0])
    assert path is not None and path.length == 0.0
    assert resample_path(path.points, 5).shape == (5, 2)


# ---- the predicate helper -------------------------------------------------------------


def test_disc_footprint_inflates_boxes_and_discs():
    box = Box2D((0.0, 0.0), (1.0, 0.5), yaw=math.pi / 2)  # rotated: 1.0 m half extent along y
    disc = Disc2D((5.0, 0.0), 0.5)
    pred = blocked_predicate([box, disc], footprint=0.3, inflation=0.1)
    pts = np.array([[0.0, 1.35], [0.0, 1.45], [0.85, 0.0], [0.95, 0.0], [5.85, 0.0], [5.95, 0.0]])
    np.testing.assert_array_equal(pred(pts), [True, False, True, False, True, False])
    assert pred(np.zeros((0, 2))).shape == (0,)


def test_box_footprint_is_an_exact_minkowski_test():
    obstacle = Box2D((0.0, 0.0), (0.5, 0.5))
    foot = Box2D((0.0, 0.0), (0.4, 0.2))  # long along x
    pred = blocked_predicate([obstacle], footprint=foot)
    # along x the reach is 0.5 + 0.4, along y 0.5 + 0.2
    np.testing.assert_array_equal(pred(np.array([[0.89, 0.0], [0.91, 0.0], [0.0, 0.69], [0.0, 0.71]])),
                                  [True, False, True, False])
    # a disc of the circumradius is more conservative than the box itself
    p = np.array([[0.91, 0.3]])
    assert not pred(p)[0]
    assert blocked_predicate([obstacle], footprint=circumradius(foot.half_extents))(p)[0]
    # inflation grows the footprint all round
    inflated = blocked_predicate([obstacle], footprint=foot, inflation=0.05)
    assert inflated(np.array([[0.93, 0.0]]))[0] and not inflated(np.array([[0.96, 0.0]]))[0]
    # a rotated footprint
    turned = blocked_predicate([obstacle], footprint=Box2D((0.0, 0.0), (0.4, 0.2), yaw=math.pi / 2))
    np.testing.assert_array_equal(turned(np.array([[0.69, 0.0], [0.71, 0.0]])), [True, False])


def test_predicate_shape_is_checked():
    with pytest.raises(ValueError, match="shape"):
        OccupancyGrid.from_predicate(LOWER, UPPER, lambda xy: np.zeros(3, bool))


def test_yaw_schedule_turns_a_long_base_lengthwise_through_a_narrow_gap():
    """A 1.0 x 0.6 m base crossing a wall through a 0.8 m gap must pass it lengthwise
    (yaw near 0 along x), although it starts and ends sideways (yaw pi/2)."""
    from smmp.basegrid import BaseFootprint, yaw_schedule

    walls = (Box2D((0.0, 1.4), (0.05, 1.0)), Box2D((0.0, -1.4), (0.05, 1.0)))  # gap y in [-0.4, 0.4]
    fp = BaseFootprint(walls, (0.5, 0.3))
    xs = np.linspace(-1.5, 1.5, 25)
    pts = np.stack([xs, np.zeros_like(xs)], axis=1)
    yaw = yaw_schedule(fp, pts, np.pi / 2, np.pi / 2, (-np.pi, np.pi), max_step=0.5)
    assert yaw is not None and yaw[0] == yaw[-1] == np.pi / 2
    assert all(fp.free(x, y, a) for (x, y), a in zip(pts, yaw))
    assert np.max(np.abs(np.diff(yaw))) <= 0.5 + 1e-9
    assert abs(np.sin(yaw[12])) < 0.35  # lengthwise in the gap
    assert not fp.free(0.0, 0.0, np.pi / 2)  # sideways it would not fit


def test_yaw_schedule_reports_a_gap_no_heading_fits():
    from smmp.basegrid import BaseFootprint, yaw_schedule

    walls = (Box2D((0.0, 1.2), (0.05, 1.0)), Box2D((0.0, -1.2), (0.05, 1.0)))  # gap 0.4 m: too narrow
    pts = np.stack([np.linspace(-1.5, 1.5, 25), np.zeros(25)], axis=1)
    assert yaw_schedule(BaseFootprint(walls, (0.5, 0.3)), pts, 0.0, 0.0, (-np.pi, np.pi), 0.5) is None


def test_the_footprint_fast_test_agrees_with_the_general_one():
    """``BaseFootprint.free`` and ``free_poses`` (all obstacles and poses at once, the IK
    seeds' test) decide as ``blocked`` does, for boxes at any yaw and discs."""
    from smmp.basegrid import BaseFootprint, Disc2D

    rng = np.random.default_rng(3)
    for _ in range(20):
        obstacles = tuple(Disc2D(tuple(rng.uniform(-3, 3, 2)), float(rng.uniform(0.05, 0.5))) if rng.random() < 0.3
                          else Box2D(tuple(rng.uniform(-3, 3, 2)), tuple(rng.uniform(0.02, 1.0, 2)),
                                     float(rng.uniform(-4, 4))) for _ in range(rng.integers(0, 8)))
        fp = BaseFootprint(obstacles, tuple(rng.uniform(0.2, 0.5, 2)))
        poses = rng.uniform(-4, 4, (200, 3))
        expected = [not fp.blocked(np.array([[x, y]]), yaw)[0] for x, y, yaw in poses]
        assert [fp.free(x, y, yaw) for x, y, yaw in poses] == expected
        assert fp.free_poses(poses[:, :2], poses[:, 2]).tolist() == expected


def test_many_points_snap_and_reach_as_one_at_a_time():
    """``snap_many`` and ``reachable_many`` (IK seeds are tested 16 at a time) answer what
    ``snap`` and ``reachable`` answer for each point, inside the grid and beyond its edge."""
    rng = np.random.default_rng(11)
    obstacles = [Box2D(tuple(rng.uniform(0.5, 5.5, 2)), tuple(rng.uniform(0.1, 1.0, 2)), float(rng.uniform(0, np.pi)))
                 for _ in range(10)]
    grid = OccupancyGrid.from_predicate(LOWER, UPPER, blocked_predicate(obstacles, 0.15), resolution=0.15)
    points = rng.uniform([-0.5, -0.5], [6.5, 4.5], (400, 2))
    start = next(p for p in points if grid.snap(p, 0.3)[0] is not None)
    cells, found, snapped = grid.snap_many(points, 0.3)
    for p, c, f, s in zip(points, cells, found, snapped):
        one, was = grid.snap(p, 0.3)
        assert f == (one is not None) and s == was
        if f:
            assert tuple(c) == one
    np.testing.assert_array_equal(grid.reachable_many(start, points), [grid.reachable(start, p) for p in points])
    assert 0 < found.sum() < len(points) and 0 < snapped.sum()  # both sides exercised
