"""The generated family of fork arenas for the aliasing sweep: two routes from
different starts merge, share a straight stretch of length L, and split to
different goals. Only L changes from one arena to the next."""

from __future__ import annotations

WIDTH_M = 11.0
HEIGHT_M = 7.0
MERGE_X = 3.0
BRANCH_M = 2.5


def fork_toml(shared_m: float) -> str:
    """The TOML of the fork arena with a shared stretch of `shared_m` metres."""
    if not 0 <= shared_m <= WIDTH_M - MERGE_X - BRANCH_M - 1.0:
        raise ValueError(f"shared length {shared_m} m does not fit the fork arena")
    y = HEIGHT_M / 2
    split = MERGE_X + shared_m
    goal_x = split + BRANCH_M
    up, down = y + 2.2, y - 2.2
    return f"""# Fork arena: routes A and B share {shared_m} m between x = {MERGE_X} and x = {split}.
name = "fork-{shared_m:g}m"

[arena]
size = [{WIDTH_M}, {HEIGHT_M}]

[floor]
grey = 0.5
patches = [ {{ rect = [0.0, 0.0, {WIDTH_M / 2}, {HEIGHT_M}], grey = 0.35 }} ]

[light]
position = [{WIDTH_M / 2}, {HEIGHT_M + 0.5}]

[[beacons]]
position = [0.0, 0.0]

[[beacons]]
position = [{WIDTH_M}, 0.0]

[[beacons]]
position = [{WIDTH_M}, {HEIGHT_M}]

[[beacons]]
position = [0.0, {HEIGHT_M}]

[[routes]]
name = "A"
waypoints = [[1.0, {up}], [{MERGE_X}, {y}], [{split}, {y}], [{goal_x}, {up}]]

[[routes]]
name = "B"
waypoints = [[1.0, {down}], [{MERGE_X}, {y}], [{split}, {y}], [{goal_x}, {down}]]
"""
