"""The generated family of fork arenas for the aliasing sweep: two routes from
different starts merge, share a straight stretch of length L, and split to
different goals. Only L changes from one arena to the next, and with it the
width once the goals would come nearer than `WALL_M` to the right wall
(L > 4 m; the arenas up to 4 m are 11 m wide)."""

from __future__ import annotations

MIN_WIDTH_M = 11.0
HEIGHT_M = 7.0
MERGE_X = 3.0
BRANCH_M = 2.5
WALL_M = 1.5


def width_m(shared_m: float) -> float:
    """The arena's width for a shared stretch of `shared_m` metres."""
    return max(MIN_WIDTH_M, MERGE_X + shared_m + BRANCH_M + WALL_M)


def fork_toml(shared_m: float) -> str:
    """The TOML of the fork arena with a shared stretch of `shared_m` metres."""
    if not 0 <= shared_m <= 20.0:
        raise ValueError(f"shared length {shared_m} m: expected 0 to 20 m")
    w = width_m(shared_m)
    y = HEIGHT_M / 2
    split = MERGE_X + shared_m
    goal_x = split + BRANCH_M
    up, down = y + 2.2, y - 2.2
    return f"""# Fork arena: routes A and B share {shared_m} m between x = {MERGE_X} and x = {split}.
name = "fork-{shared_m:g}m"

[arena]
size = [{w}, {HEIGHT_M}]

[floor]
grey = 0.5
patches = [ {{ rect = [0.0, 0.0, {w / 2}, {HEIGHT_M}], grey = 0.35 }} ]

[light]
position = [{w / 2}, {HEIGHT_M + 0.5}]

[[beacons]]
position = [0.0, 0.0]

[[beacons]]
position = [{w}, 0.0]

[[beacons]]
position = [{w}, {HEIGHT_M}]

[[beacons]]
position = [0.0, {HEIGHT_M}]

[[routes]]
name = "A"
waypoints = [[1.0, {up}], [{MERGE_X}, {y}], [{split}, {y}], [{goal_x}, {up}]]

[[routes]]
name = "B"
waypoints = [[1.0, {down}], [{MERGE_X}, {y}], [{split}, {y}], [{goal_x}, {down}]]
"""
